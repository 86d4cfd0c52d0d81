// Figures (by scripts/plot_run.py) and report.html.
#include "skillab/pipeline/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>

#include "skillab/config.hpp"
#include "skillab/io.hpp"

#ifndef SKILLAB_SOURCE_CONFIG_DIR
#define SKILLAB_SOURCE_CONFIG_DIR ""
#endif
#ifndef SKILLAB_INSTALL_CONFIG_DIR
#define SKILLAB_INSTALL_CONFIG_DIR ""
#endif

extern char** environ;

namespace fs = std::filesystem;

namespace skillab::pipeline {

namespace {

fs::path find_script() {
  std::vector<fs::path> dirs;
  if (const char* d = std::getenv("SKILLAB_SCRIPTS_DIR"); d && *d) dirs.emplace_back(d);
  if (*SKILLAB_SOURCE_CONFIG_DIR)
    dirs.push_back(fs::path(SKILLAB_SOURCE_CONFIG_DIR).parent_path() / "scripts");
  if (*SKILLAB_INSTALL_CONFIG_DIR)
    dirs.push_back(fs::path(SKILLAB_INSTALL_CONFIG_DIR).parent_path() / "scripts");
  for (const auto& d : dirs) {
    std::error_code ec;
    if (fs::is_regular_file(d / "plot_run.py", ec)) return d / "plot_run.py";
  }
  return {};
}

std::string text_of(const ConfigNode* n) {
  if (!n || n->is_null()) return "–";
  if (!n->is_scalar()) return "…";
  return n->text();
}

std::string fixed(const ConfigNode* n, int digits, double scale = 1.0, const char* suffix = "") {
  if (!n || !n->is_scalar()) return "–";
  try {
    const double v = n->as_double() * scale;
    if (!std::isfinite(v)) return "–";
    char b[64];
    std::snprintf(b, sizeof b, "%.*f%s", digits, v, suffix);
    return b;
  } catch (const std::exception&) {
    return html_escape(n->text());
  }
}

}  // namespace

bool draw_figures(const fs::path& run_dir) {
  const fs::path python = "/usr/bin/python3";
  std::error_code ec;
  if (!fs::exists(python, ec)) {
    spdlog::warn("no figures: {} is missing (install python3-matplotlib)", python.string());
    return false;
  }
  const fs::path script = find_script();
  if (script.empty()) {
    spdlog::warn("no figures: scripts/plot_run.py not found (set SKILLAB_SCRIPTS_DIR)");
    return false;
  }
  const std::string py = python.string(), sc = script.string(), dir = run_dir.string();
  char* argv[] = {const_cast<char*>(py.c_str()), const_cast<char*>(sc.c_str()),
                  const_cast<char*>(dir.c_str()), nullptr};
  pid_t pid;
  if (posix_spawn(&pid, py.c_str(), nullptr, nullptr, argv, environ) != 0) {
    spdlog::warn("no figures: cannot start {}", py);
    return false;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    spdlog::warn("figures: {} {} failed (exit {}); is python3-matplotlib installed?", py, sc,
                 WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    return false;
  }
  return true;
}

void write_report(const fs::path& run_dir) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>skillab run "
       "report</title>\n<style>"
       "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}"
       "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px "
       "10px;text-align:right}"
       "th{background:#eee}td.l{text-align:left}img{max-width:100%;border:1px solid "
       "#ddd;margin:0.5em 0}"
       ".note{color:#555;font-size:90%}</style></head><body>\n";
  h << "<h1>What this run learned</h1>\n";
  ConfigNode s;
  bool have = false;
  try {
    s = ConfigNode::load_file((run_dir / "summary.json").string());
    have = s.is_map();
  } catch (const std::exception& e) {
    h << "<p>summary.json could not be read: " << html_escape(e.what()) << "</p>\n";
  }
  if (have) {
    const ConfigNode* plugins = s.find("plugins");
    h << "<p class=\"note\">config " << html_escape(text_of(s.find("config"))) << ", seed "
      << html_escape(text_of(s.find("seed")));
    if (plugins && plugins->is_map()) {
      h << "; plugins:";
      for (const auto& e : plugins->entries())
        h << " " << html_escape(e.key) << "=" << html_escape(text_of(&e.value));
    }
    h << "</p>\n";
    h << "<p>The robot explored with its options; curiosity picked which option to watch, and each "
         "time a "
         "slow-feature abstraction stopped improving (its clustering error fell below δ = "
      << fixed(s.find("delta"), 2)
      << ") it was frozen and a skill was built on it. Ground-truth labels were used only below, "
         "to say "
         "what each abstraction turned out to encode.</p>\n";
    if (const ConfigNode* o = s.find("outcome"); o && o->is_scalar())
      h << "<p><b>" << html_escape(o->text()) << "</b></p>\n";
    h << "<h2>Abstractions</h2>\n<table><tr><th>id</th><th>option</th><th>samples until frozen</th>"
         "<th>encodes</th><th>agreement</th><th>chance</th><th>pose "
         "only</th><th>pose and hand</th><th>on the random walk</th><th>loaded</th></tr>\n";
    const ConfigNode* abs = s.find("abstractions");
    if (abs && abs->is_sequence())
      for (const auto& a : abs->items())
        h << "<tr><td>" << text_of(a.find("id")) << "</td><td class=l>"
          << html_escape(text_of(a.find("option"))) << "</td><td>"
          << text_of(a.find("samples_until_frozen")) << "</td><td class=l><b>"
          << html_escape(text_of(a.find("matched_label"))) << "</b></td><td><b>"
          << fixed(a.find("agreement"), 3) << "</b></td><td>" << fixed(a.find("chance"), 3)
          << "</td><td>" << fixed(a.find("pose_only"), 3) << "</td><td>"
          << fixed(a.find("pose_hand"), 3) << "</td><td>"
          << (a.find("random_walk") ? fixed(a.find("random_walk")->find("agreement"), 3) : "–")
          << "</td><td>" << text_of(a.find("loaded")) << "</td></tr>\n";
    h << "</table>\n<p class=\"note\">agreement: the share of a fresh exploration run in which the "
         "quantized "
         "feature equals the label (best sign). chance: always guessing the majority value. pose "
         "only: the "
         "best any function of the hand's grid cell can do; pose and hand: the best any function "
         "of the cell and the robot's hand command can do. on the random walk: the agreement with "
         "the same label on a fresh random walk.</p>\n";
    h << "<h2>Skills</h2>\n<table><tr><th>id</th><th>abstraction</th><th>event</th><th>success</th>"
         "<th>mean steps</th><th>random walk success</th><th>random walk "
         "steps</th><th>episodes</th>"
         "<th>horizon</th></tr>\n";
    const ConfigNode* sk = s.find("skills");
    if (sk && sk->is_sequence())
      for (const auto& k : sk->items())
        h << "<tr><td>" << text_of(k.find("id")) << "</td><td>" << text_of(k.find("abstraction"))
          << "</td><td class=l>" << html_escape(text_of(k.find("event"))) << "</td><td><b>"
          << fixed(k.find("success_rate"), 0, 100.0, " %") << "</b></td><td>"
          << fixed(k.find("mean_steps"), 1) << "</td><td>"
          << fixed(k.find("random_walk_success_rate"), 0, 100.0, " %") << "</td><td>"
          << fixed(k.find("random_walk_mean_steps"), 1) << "</td><td>"
          << text_of(k.find("episodes")) << "</td><td>" << text_of(k.find("horizon"))
          << "</td></tr>\n";
    h << "</table>\n";
    h << "<h2>Options</h2>\n<table><tr><th>option</th><th>kind</th><th>iterations</th><th>gated</"
         "th>"
         "<th>share</th><th>share after the first module</th></tr>\n";
    const ConfigNode* op = s.find("options");
    if (op && op->is_sequence())
      for (const auto& o : op->items())
        h << "<tr><td class=l>" << html_escape(text_of(o.find("name"))) << "</td><td class=l>"
          << html_escape(text_of(o.find("kind"))) << "</td><td>" << text_of(o.find("iterations"))
          << "</td><td>" << text_of(o.find("gated_iterations")) << "</td><td>"
          << fixed(o.find("share"), 0, 100.0, " %") << "</td><td>"
          << fixed(o.find("share_after_first_module"), 0, 100.0, " %") << "</td></tr>\n";
    h << "</table>\n";
    const ConfigNode* t = s.find("totals");
    if (t && t->is_map()) {
      h << "<h2>Totals</h2>\n<table>";
      for (const auto& e : t->entries())
        h << "<tr><td class=l>" << html_escape(e.key) << "</td><td>"
          << (e.value.is_scalar() && e.value.text().find('.') != std::string::npos
                  ? fixed(&e.value, 2)
                  : text_of(&e.value))
          << "</td></tr>";
      h << "</table>\n";
    }
  }
  h << "<h2>Figures</h2>\n";
  std::vector<fs::path> figs;
  std::error_code ec;
  if (fs::is_directory(run_dir / "figures", ec))
    for (const auto& e : fs::directory_iterator(run_dir / "figures", ec))
      if (e.path().extension() == ".png") figs.push_back(e.path());
  std::sort(figs.begin(), figs.end());
  if (figs.empty()) h << "<p>No figures were drawn (see run.log).</p>\n";
  for (const auto& f : figs) {
    const std::string rel = "figures/" + f.filename().string();
    h << "<h3>" << html_escape(f.stem().string()) << "</h3>\n<a href=\"" << rel << "\"><img src=\""
      << rel << "\"></a>\n";
  }
  h << "<p class=\"note\">Files: summary.json (these numbers), metrics.csv (one row per curiosity "
       "iteration), "
       "samples.csv (one row per step), abstractions/ and skills/ (loadable with "
       "abstractions.load), "
       "run.log.</p>\n</body></html>\n";
  write_file_atomic(run_dir / "report.html", h.str());
}

}  // namespace skillab::pipeline
