// Figures (by scripts/plot_run.py) and report.html.
#include "skillab/pipeline/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <spdlog/spdlog.h>

#include "skillab/io.hpp"
#include "skillab/json.hpp"
#include "skillab/process.hpp"

namespace fs = std::filesystem;

namespace skillab::pipeline {

namespace {

// Member `key` of object `j`, or nullptr.
const json* at(const json* j, const char* key) {
  if (!j || !j->is_object()) return nullptr;
  const auto it = j->find(key);
  return it == j->end() ? nullptr : &*it;
}

std::string text_of(const json* n) {
  if (!n || n->is_null()) return "–";
  if (n->is_structured()) return "…";
  if (n->is_string()) return n->get<std::string>();
  return n->dump();
}

// A number with `digits` decimals ("–" when absent or null, which is how a value that was not
// measured is written).
std::string fixed(const json* n, int digits, double scale = 1.0, const char* suffix = "") {
  if (!n || n->is_null() || n->is_structured()) return "–";
  if (!n->is_number()) return html_escape(text_of(n));
  const double v = n->get<double>() * scale;
  if (!std::isfinite(v)) return "–";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f%s", digits, v, suffix);
  return b;
}

}  // namespace

bool draw_figures(const fs::path& run_dir) {
  const fs::path python = "/usr/bin/python3";
  std::error_code ec;
  if (!fs::exists(python, ec)) {
    spdlog::warn("no figures: {} is missing (install python3-matplotlib)", python.string());
    return false;
  }
  const fs::path script = find_script("plot_run.py");
  if (script.empty()) {
    spdlog::warn("no figures: scripts/plot_run.py not found (set SKILLAB_SCRIPTS_DIR)");
    return false;
  }
  std::string out;
  const int code = run_capture({python.string(), script.string(), run_dir.string()}, &out);
  if (code != 0) {
    spdlog::warn("figures: {} {} failed (exit {}); is python3-matplotlib installed? {}",
                 python.string(), script.string(), code, out);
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
  json summary;
  bool have = false;
  try {
    summary = load_json(run_dir / "summary.json");
    have = summary.is_object();
  } catch (const std::exception& e) {
    h << "<p>summary.json could not be read: " << html_escape(e.what()) << "</p>\n";
  }
  if (have) {
    const json* s = &summary;
    const json* plugins = at(s, "plugins");
    h << "<p class=\"note\">config " << html_escape(text_of(at(s, "config"))) << ", seed "
      << html_escape(text_of(at(s, "seed")));
    if (plugins && plugins->is_object()) {
      h << "; plugins:";
      for (const auto& [k, v] : plugins->items())
        h << " " << html_escape(k) << "=" << html_escape(text_of(&v));
    }
    h << "</p>\n";
    h << "<p>The robot explored with its options; curiosity picked which option to watch, and each "
         "time a "
         "slow-feature abstraction stopped improving (its clustering error fell below δ = "
      << fixed(at(s, "delta"), 2)
      << ") it was frozen and a skill was built on it. Ground-truth labels were used only below, "
         "to say "
         "what each abstraction turned out to encode.</p>\n";
    if (const json* o = at(s, "outcome"); o && o->is_string())
      h << "<p><b>" << html_escape(text_of(o)) << "</b></p>\n";
    h << "<h2>Abstractions</h2>\n<table><tr><th>id</th><th>option</th><th>samples until frozen</th>"
         "<th>encodes</th><th>agreement</th><th>chance</th><th>pose "
         "only</th><th>pose and hand</th><th>on the random walk</th><th>adds to own "
         "state</th><th>loaded</th></tr>\n";
    const json* abs = at(s, "abstractions");
    if (abs && abs->is_array())
      for (const json& a : *abs)
        h << "<tr><td>" << text_of(at(&a, "id")) << "</td><td class=l>"
          << html_escape(text_of(at(&a, "option"))) << "</td><td>"
          << text_of(at(&a, "samples_until_frozen")) << "</td><td class=l><b>"
          << html_escape(text_of(at(&a, "encodes"))) << "</b> ("
          << html_escape(text_of(at(&a, "matched_label"))) << ")</td><td><b>"
          << fixed(at(&a, "agreement"), 3) << "</b></td><td>" << fixed(at(&a, "chance"), 3)
          << "</td><td>" << fixed(at(&a, "pose_only"), 3) << "</td><td>"
          << fixed(at(&a, "pose_hand"), 3) << "</td><td>"
          << fixed(at(at(&a, "random_walk"), "agreement"), 3) << "</td><td>"
          << fixed(at(&a, "information"), 2) << "</td><td>" << text_of(at(&a, "loaded"))
          << "</td></tr>\n";
    h << "</table>\n<p class=\"note\">agreement: the share of a fresh exploration run in which the "
         "quantized "
         "feature equals the label (best sign). chance: always guessing the majority value. pose "
         "only: the "
         "best any function of the hand's grid cell can do; pose and hand: the best any function "
         "of the cell and the robot's hand command can do. on the random walk: the agreement with "
         "the same label on a fresh random walk. encodes: the best single label, or the OR / AND "
         "of two labels where that agrees at least 0.05 better. adds to own state: how much of "
         "the feature's state its own past tells beyond the robot's cell and hand command, on "
         "the same run, without labels (I(q<sub>t</sub>; q<sub>t-1</sub> | cell, hand) / "
         "H(q<sub>t</sub>); about 0 for a copy of the robot's own state).</p>\n";
    h << "<h2>Skills</h2>\n<table><tr><th>id</th><th>abstraction</th><th>event</th><th>success</th>"
         "<th>mean steps</th><th>failed, feature changed</th><th>failed, cup pushed off its "
         "spot</th><th>random walk success</th><th>random walk steps</th><th>episodes</th>"
         "<th>horizon</th></tr>\n";
    const json* sk = at(s, "skills");
    if (sk && sk->is_array())
      for (const json& k : *sk)
        h << "<tr><td>" << text_of(at(&k, "id")) << "</td><td>" << text_of(at(&k, "abstraction"))
          << "</td><td class=l>" << html_escape(text_of(at(&k, "event"))) << "</td><td><b>"
          << fixed(at(&k, "success_rate"), 0, 100.0, " %") << "</b></td><td>"
          << fixed(at(&k, "mean_steps"), 1) << "</td><td>"
          << text_of(at(&k, "feature_changes_without_event")) << "</td><td>"
          << text_of(at(&k, "failures_cup_displaced")) << "</td><td>"
          << fixed(at(&k, "random_walk_success_rate"), 0, 100.0, " %") << "</td><td>"
          << fixed(at(&k, "random_walk_mean_steps"), 1) << "</td><td>"
          << text_of(at(&k, "episodes")) << "</td><td>" << text_of(at(&k, "horizon"))
          << "</td></tr>\n";
    h << "</table>\n<p class=\"note\">success: the share of the episodes in which the event "
         "happened within the horizon. failed, feature changed: failed episodes the skill ended "
         "because its own feature changed without the event. failed, cup pushed off its spot: "
         "failed episodes in which the cup stood displaced at some step.</p>\n";
    h << "<h2>Options</h2>\n<table><tr><th>option</th><th>kind</th><th>iterations</th><th>gated</"
         "th>"
         "<th>share</th><th>share after the first module</th></tr>\n";
    const json* op = at(s, "options");
    if (op && op->is_array())
      for (const json& o : *op)
        h << "<tr><td class=l>" << html_escape(text_of(at(&o, "name"))) << "</td><td class=l>"
          << html_escape(text_of(at(&o, "kind"))) << "</td><td>" << text_of(at(&o, "iterations"))
          << "</td><td>" << text_of(at(&o, "gated_iterations")) << "</td><td>"
          << fixed(at(&o, "share"), 0, 100.0, " %") << "</td><td>"
          << fixed(at(&o, "share_after_first_module"), 0, 100.0, " %") << "</td></tr>\n";
    h << "</table>\n";
    const json* t = at(s, "totals");
    if (t && t->is_object()) {
      h << "<h2>Totals</h2>\n<table>";
      for (const auto& [k, v] : t->items())
        h << "<tr><td class=l>" << html_escape(k) << "</td><td>"
          << (v.is_number_float() ? fixed(&v, 2) : text_of(&v)) << "</td></tr>";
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
