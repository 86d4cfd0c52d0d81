// Results tables, grouping over seeds, plots and the HTML page of a sweep (see
// results.hpp).
#include "skillab/sweep/results.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "skillab/io.hpp"
#include "skillab/process.hpp"
#include "skillab/sweep/execute.hpp"

namespace fs = std::filesystem;

namespace skillab::sweep {

namespace {

void flatten_into(const json& j, const std::string& prefix, std::size_t max_array, int depth,
                  std::vector<std::pair<std::string, json>>& out) {
  if (depth > 8) return;
  auto child = [&](const std::string& k) { return prefix.empty() ? k : prefix + "." + k; };
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) flatten_into(v, child(k), max_array, depth + 1, out);
  } else if (j.is_array()) {
    if (j.size() > max_array) return;
    for (std::size_t i = 0; i < j.size(); ++i)
      flatten_into(j[i], child(std::to_string(i)), max_array, depth + 1, out);
  } else if (!prefix.empty()) {
    out.emplace_back(prefix, j);
  }
}

std::string cell_of(const json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number()) return format_number(v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  return "";  // null (a number not measured) and anything else
}

bool as_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

std::string html_table(const std::vector<std::string>& cols,
                       const std::vector<std::vector<std::string>>& rows, std::size_t status_col,
                       std::size_t link_col) {
  std::ostringstream o;
  o << "<table>\n<tr>";
  for (const auto& c : cols) o << "<th>" << html_escape(c) << "</th>";
  o << "</tr>\n";
  for (const auto& r : rows) {
    o << "<tr>";
    for (std::size_t i = 0; i < r.size(); ++i) {
      std::string cls;
      if (i == status_col) cls = " class=\"st-" + html_escape(r[i]) + "\"";
      o << "<td" << cls << ">";
      if (i == link_col)
        o << "<a href=\"" << html_escape(r[i]) << "/\">" << html_escape(r[i]) << "</a>";
      else
        o << html_escape(r[i]);
      o << "</td>";
    }
    o << "</tr>\n";
  }
  o << "</table>\n";
  return o.str();
}

}  // namespace

const std::vector<std::string> kHeadlineMetrics = {"wall_seconds",
                                                   "totals.new_modules",
                                                   "totals.samples",
                                                   "totals.wall_seconds",
                                                   "abstractions.*.agreement",
                                                   "abstractions.*.samples_until_frozen",
                                                   "skills.*.success_rate",
                                                   "skills.*.random_walk_success_rate",
                                                   "skills.*.mean_steps"};

bool glob_match(const std::string& pattern, const std::string& name) {
  // Dots become slashes so that FNM_PATHNAME keeps '*' within one key of the dotted path.
  std::string p = pattern, n = name;
  std::replace(p.begin(), p.end(), '.', '/');
  std::replace(n.begin(), n.end(), '.', '/');
  return fnmatch(p.c_str(), n.c_str(), FNM_PATHNAME) == 0;
}

std::vector<std::pair<std::string, json>> flatten_json(const json& j, std::size_t max_array) {
  std::vector<std::pair<std::string, json>> out;
  flatten_into(j, "", max_array, 0, out);
  return out;
}

std::size_t ResultsTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  return std::string::npos;
}

ResultsTable build_results(const Sweep& sweep, std::vector<std::string>* warnings) {
  ResultsTable t;
  t.columns.push_back("job");
  for (const auto& p : sweep.params) t.columns.push_back(p);
  for (const char* c : {"status", "exit_code", "wall_seconds", "error"}) t.columns.push_back(c);
  const std::size_t fixed = t.columns.size();
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < t.columns.size(); ++i) index[t.columns[i]] = i;
  // Per summary column: seen a value that is not a number?
  std::vector<bool> non_numeric;
  std::vector<bool> has_value;

  for (std::size_t i = 0; i < sweep.jobs.size(); ++i) {
    const Job& job = sweep.jobs[i];
    std::vector<std::string> row(t.columns.size());
    row[0] = job.dir;
    for (const auto& [k, v] : job.values) row[index[k]] = v;
    const RunStatus st = read_status(sweep, i);
    row[index["status"]] = st.status;
    row[index["exit_code"]] = st.exit_code >= 0 ? std::to_string(st.exit_code)
                              : st.signal       ? "signal " + std::to_string(st.signal)
                                                : "";
    row[index["wall_seconds"]] = st.status == "missing" || st.status == "running"
                                     ? ""
                                     : format_number(std::round(st.wall_seconds * 1000.0) / 1000.0);
    row[index["error"]] = st.error;
    const fs::path summary = sweep.job_dir(i) / "summary.json";
    std::error_code ec;
    if (fs::is_regular_file(summary, ec)) {
      try {
        const json j = load_json(summary);
        for (auto& [key, value] : flatten_json(j)) {
          if (std::find(sweep.params.begin(), sweep.params.end(), key) != sweep.params.end())
            continue;
          std::string col = key;
          auto it = index.find(col);
          if (it != index.end() && it->second < fixed) col = "summary." + key;
          it = index.find(col);
          std::size_t c;
          if (it == index.end()) {
            c = t.columns.size();
            t.columns.push_back(col);
            index[col] = c;
            for (auto& r : t.rows) r.emplace_back();
            row.emplace_back();
            non_numeric.resize(c - fixed + 1, false);
            has_value.resize(c - fixed + 1, false);
          } else {
            c = it->second;
          }
          row[c] = cell_of(value);
          if (!row[c].empty()) {
            has_value[c - fixed] = true;
            if (!value.is_number() && !value.is_boolean()) non_numeric[c - fixed] = true;
          }
        }
      } catch (const std::exception& e) {
        if (warnings)
          warnings->push_back("job " + job.dir + ": unreadable summary.json: " + e.what());
      }
    }
    row.resize(t.columns.size());
    t.rows.push_back(std::move(row));
  }
  t.metrics.push_back("wall_seconds");
  for (std::size_t c = fixed; c < t.columns.size(); ++c)
    if (has_value[c - fixed] && !non_numeric[c - fixed]) t.metrics.push_back(t.columns[c]);
  return t;
}

std::vector<GroupStat> summarize(const Sweep& sweep, const ResultsTable& t) {
  std::vector<std::size_t> gcols;
  for (const auto& p : sweep.params)
    if (p != sweep.seed_param) gcols.push_back(t.column(p));
  const std::size_t status = t.column("status");
  std::vector<std::vector<std::string>> groups;
  std::vector<std::vector<std::size_t>> members;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    std::vector<std::string> g;
    for (const auto c : gcols) g.push_back(t.rows[r][c]);
    auto it = std::find(groups.begin(), groups.end(), g);
    if (it == groups.end()) {
      groups.push_back(g);
      members.emplace_back();
      it = groups.end() - 1;
    }
    members[static_cast<std::size_t>(it - groups.begin())].push_back(r);
  }
  std::vector<GroupStat> out;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    for (const auto& m : t.metrics) {
      const std::size_t c = t.column(m);
      GroupStat s;
      s.group = groups[g];
      s.metric = m;
      s.runs = members[g].size();
      std::vector<double> v;
      for (const auto r : members[g]) {
        double x;
        if (t.rows[r][status] == "ok" && as_double(t.rows[r][c], x)) v.push_back(x);
      }
      s.n = v.size();
      if (!v.empty()) {
        double sum = 0;
        for (const double x : v) sum += x;
        s.mean = sum / static_cast<double>(v.size());
        double ss = 0;
        for (const double x : v) ss += (x - s.mean) * (x - s.mean);
        s.std = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
        s.min = *std::min_element(v.begin(), v.end());
        s.max = *std::max_element(v.begin(), v.end());
      }
      out.push_back(s);
    }
  }
  return out;
}

std::string to_csv(const std::vector<std::string>& columns,
                   const std::vector<std::vector<std::string>>& rows) {
  std::string out;
  auto line = [&](const std::vector<std::string>& r) {
    for (std::size_t i = 0; i < r.size(); ++i) out += (i ? "," : "") + csv_field(r[i]);
    out += "\n";
  };
  line(columns);
  for (const auto& r : rows) line(r);
  return out;
}

std::pair<std::vector<std::string>, std::vector<std::vector<std::string>>> summary_table(
    const Sweep& sweep, const std::vector<GroupStat>& stats) {
  std::vector<std::string> cols;
  for (const auto& p : sweep.params)
    if (p != sweep.seed_param) cols.push_back(p);
  for (const char* c : {"metric", "runs", "n", "mean", "std", "min", "max"}) cols.push_back(c);
  std::vector<std::vector<std::string>> rows;
  for (const auto& s : stats) {
    std::vector<std::string> r = s.group;
    r.push_back(s.metric);
    r.push_back(std::to_string(s.runs));
    r.push_back(std::to_string(s.n));
    for (const double v : {s.mean, s.std, s.min, s.max}) r.push_back(s.n ? format_number(v) : "");
    rows.push_back(std::move(r));
  }
  return {cols, rows};
}

CollectReport collect(const Sweep& sweep, const CollectOptions& opt) {
  CollectReport rep;
  const ResultsTable t = build_results(sweep, &rep.warnings);
  const std::size_t sc = t.column("status");
  rep.jobs = t.rows.size();
  for (const auto& r : t.rows) {
    const std::string& s = r[sc];
    if (s == "ok")
      ++rep.ok;
    else if (s == "failed")
      ++rep.failed;
    else if (s == "interrupted")
      ++rep.interrupted;
    else if (s == "running")
      ++rep.running;
    else
      ++rep.missing;
  }
  write_file_atomic(sweep.root / "results.csv", to_csv(t.columns, t.rows));
  const auto stats = summarize(sweep, t);
  const auto [scols, srows] = summary_table(sweep, stats);
  write_file_atomic(sweep.root / "summary.csv", to_csv(scols, srows));

  // Which metrics to plot: the spec's plot_metrics, else the pipeline's headline numbers, else all.
  auto select = [&](const std::vector<std::string>& patterns) {
    std::vector<std::string> out;
    for (const auto& m : t.metrics)
      for (const auto& pat : patterns)
        if (glob_match(pat, m)) {
          out.push_back(m);
          break;
        }
    return out;
  };
  std::vector<std::string> plot;
  if (!sweep.plot_metrics.empty()) {
    plot = select(sweep.plot_metrics);
  } else {
    plot = select(kHeadlineMetrics);
    if (plot.size() <= 1) plot = t.metrics;  // only wall_seconds: a summary.json of another layout
  }
  if (plot.size() > 40) {
    rep.warnings.push_back("plotting the first 40 of " + std::to_string(plot.size()) +
                           " metrics; choose others with plot_metrics: in the sweep spec");
    plot.resize(40);
  }
  const fs::path plots_dir = sweep.root / "plots";
  if (opt.plots && rep.ok > 0 && !plot.empty() && !sweep.params.empty()) {
    const std::string script = find_script("plot_sweep.py").string();
    std::string python = opt.python;
    if (const char* p = std::getenv("SKILLAB_PYTHON")) python = p;
    if (script.empty()) {
      rep.warnings.push_back(
          "scripts/plot_sweep.py not found (set "
          "SKILLAB_SCRIPTS_DIR); no plots");
    } else {
      std::error_code ec;
      fs::remove_all(plots_dir, ec);
      fs::create_directories(plots_dir);
      std::vector<std::string> argv = {python,
                                       script,
                                       (sweep.root / "results.csv").string(),
                                       plots_dir.string(),
                                       "--seed",
                                       sweep.seed_param,
                                       "--params"};
      for (const auto& p : sweep.params)
        if (p != sweep.seed_param) argv.push_back(p);
      argv.push_back("--metrics");
      for (const auto& m : plot) argv.push_back(m);
      std::string out;
      const int code = run_capture(argv, &out);
      if (code == 3) {
        rep.warnings.push_back("no plots: " + python +
                               " cannot import matplotlib (install "
                               "python3-matplotlib, or set SKILLAB_PYTHON)");
      } else if (code != 0) {
        rep.warnings.push_back("plot_sweep.py failed (exit " + std::to_string(code) + "): " + out);
      }
      for (const auto& e : fs::directory_iterator(plots_dir, ec))
        if (e.path().extension() == ".png")
          rep.plots.push_back("plots/" + e.path().filename().string());
      std::sort(rep.plots.begin(), rep.plots.end());
    }
  }

  // index.html
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>sweep "
    << html_escape(sweep.name)
    << "</"
       "title>\n<style>body{font-family:sans-serif;margin:2em}table{border-"
       "collapse:collapse;"
       "font-size:13px;margin-bottom:2em}td,th{border:1px solid "
       "#ccc;padding:3px 6px;text-align:"
       "left}th{background:#eee}.st-ok{background:#dfd}.st-failed{background:#"
       "fdd}"
       ".st-interrupted{background:#ffd}.st-missing,.st-running{background:#"
       "eef}img{max-width:"
       "48%;margin:4px;border:1px solid "
       "#ddd}code{background:#f4f4f4}</style></head><body>\n";
  h << "<h1>sweep " << html_escape(sweep.name) << "</h1>\n<p>base <code>"
    << html_escape(sweep.base.string()) << "</code>";
  if (!sweep.spec_file.empty())
    h << ", spec <code>" << html_escape(sweep.spec_file.string()) << "</code>";
  h << "</p>\n";
  if (!sweep.common.empty()) {
    h << "<p>every run:";
    for (const auto& c : sweep.common) h << " <code>" << html_escape(c) << "</code>";
    h << "</p>\n";
  }
  h << "<p>" << rep.jobs << " runs: " << rep.ok << " ok, " << rep.failed << " failed, "
    << rep.interrupted << " interrupted, " << rep.running << " running, " << rep.missing
    << " not run. Files: <a href=\"results.csv\">results.csv</a>, <a "
       "href=\"summary.csv\">"
       "summary.csv</a>, <a href=\"sweep.json\">sweep.json</a>. Collected "
    << utc_now() << ".</p>\n";
  for (const auto& w : rep.warnings) h << "<p><b>warning:</b> " << html_escape(w) << "</p>\n";
  if (!rep.plots.empty()) {
    h << "<h2>Plots</h2>\n<p>dots: each seed's value; line: the median over seeds; bar: lowest "
         "to highest seed</p>\n";
    for (const auto& p : rep.plots) h << "<a href=\"" << p << "\"><img src=\"" << p << "\"></a>\n";
  }
  h << "<h2>Summary over seeds</h2>\n"
    << html_table(scols, srows, std::string::npos, std::string::npos);
  h << "<h2>Runs</h2>\n" << html_table(t.columns, t.rows, sc, 0);
  h << "</body></html>\n";
  write_file_atomic(sweep.root / "index.html", h.str());
  return rep;
}

}  // namespace skillab::sweep
