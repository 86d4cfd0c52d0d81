// Results of a sweep: summary.json files flatten into one table, runs group
// over seeds with hand-checked means and standard deviations (failed runs left
// out), CSV quoting is exact, and collect() writes the tables, the plots and
// the page.
#include <gtest/gtest.h>

#include <cmath>

#include "skillab/sweep/execute.hpp"
#include "skillab/sweep/results.hpp"
#include "skillab/sweep/spec.hpp"
#include "test_util.hpp"

namespace sw = skillab::sweep;
using sweeptest::TempDir;
using sweeptest::write;

namespace {

// A sweep a=1,2 x seed 0..2 whose job directories are filled by hand.
sw::Sweep hand_sweep(const fs::path& dir) {
  const auto cfg = sweeptest::fake_config(dir);
  const sw::SweepSpec spec = sw::spec_from_args(cfg, {"a=1,2", "seed=range(0,3)"});
  sw::Sweep s = sw::make_sweep(spec, dir / "out", "/bin/true");
  fs::create_directories(s.root);
  const double m[6] = {1, 2, 4, 10, 20, 1000};
  for (std::size_t i = 0; i < 6; ++i) {
    fs::create_directories(s.job_dir(i));
    sw::RunStatus st;
    st.status = i == 5 ? "failed" : "ok";
    st.exit_code = i == 5 ? 1 : 0;
    st.wall_seconds = 1.5 * static_cast<double>(i);
    sw::write_status(s.job_dir(i), st);
    write(s.job_dir(i) / "summary.json",
          "{\"m\": " + std::to_string(m[i]) +
              ", \"label\": \"toppled\", \"flag\": " + (i % 2 ? "true" : "false") +
              ", \"seed\": 99, \"wall_seconds\": 3, \"skills\": "
              "[{\"success_rate\": 0.5}]}");
  }
  return s;
}

const sw::GroupStat& find(const std::vector<sw::GroupStat>& st, const std::string& a,
                          const std::string& metric) {
  for (const auto& s : st)
    if (s.group == std::vector<std::string>{a} && s.metric == metric) return s;
  throw std::runtime_error("no group " + a + " " + metric);
}

}  // namespace

// Nested objects and short arrays flatten to dotted keys; long arrays (per-step
// data) are dropped.
TEST(SweepResults, FlattensSummaryJson) {
  const auto j = skillab::parse_json(
      R"({"a": 1, "b": {"c": [10, {"d": "x"}]}, "long": [1,2,3,4], "e": null, "f": true})");
  const auto flat = sw::flatten_json(j, 3);
  std::vector<std::string> keys;
  for (const auto& [k, v] : flat) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"a", "b.c.0", "b.c.1.d", "e", "f"}));
}

// The table has one row per job with the swept values, status and summary
// numbers; grouping over seeds gives the means and sample standard deviations
// computed by hand, without the failed run.
TEST(SweepResults, GroupsOverSeedsByHand) {
  TempDir t;
  const sw::Sweep s = hand_sweep(t.path);
  std::vector<std::string> warnings;
  const sw::ResultsTable table = sw::build_results(s, &warnings);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(table.columns,
            (std::vector<std::string>{"job", "a", "seed", "status", "exit_code", "wall_seconds",
                                      "error", "m", "label", "flag", "summary.wall_seconds",
                                      "skills.0.success_rate"}));
  EXPECT_EQ(table.metrics,
            (std::vector<std::string>{"wall_seconds", "m", "flag", "summary.wall_seconds",
                                      "skills.0.success_rate"}));
  ASSERT_EQ(table.rows.size(), 6u);
  EXPECT_EQ(table.rows[4], (std::vector<std::string>{"0004", "2", "1", "ok", "0", "6", "", "20",
                                                     "toppled", "0", "3", "0.5"}));
  const auto stats = sw::summarize(s, table);
  const auto& g1 = find(stats, "1", "m");
  EXPECT_EQ(g1.runs, 3u);
  EXPECT_EQ(g1.n, 3u);
  EXPECT_NEAR(g1.mean, 7.0 / 3.0, 1e-12);
  EXPECT_NEAR(g1.std, std::sqrt(7.0 / 3.0), 1e-12);  // ((16 + 1 + 25) / 9) / 2
  EXPECT_EQ(g1.min, 1.0);
  EXPECT_EQ(g1.max, 4.0);
  const auto& g2 = find(stats, "2", "m");
  EXPECT_EQ(g2.runs, 3u);
  EXPECT_EQ(g2.n, 2u) << "the failed run must not count";
  EXPECT_NEAR(g2.mean, 15.0, 1e-12);
  EXPECT_NEAR(g2.std, std::sqrt(50.0), 1e-12);
  const auto& f1 = find(stats, "1", "flag");
  EXPECT_NEAR(f1.mean, 1.0 / 3.0, 1e-12);
  const auto& w2 = find(stats, "2", "wall_seconds");
  EXPECT_NEAR(w2.mean, (4.5 + 6.0) / 2, 1e-12);
  const auto [cols, rows] = sw::summary_table(s, stats);
  EXPECT_EQ(cols,
            (std::vector<std::string>{"a", "metric", "runs", "n", "mean", "std", "min", "max"}));
  EXPECT_EQ(rows.size(), 10u);
}

// A job without summary.json, with a malformed one, or never started still gets
// its row.
TEST(SweepResults, ToleratesMissingAndMalformedFiles) {
  TempDir t;
  const sw::Sweep s = hand_sweep(t.path);
  fs::remove(s.job_dir(0) / "summary.json");
  write(s.job_dir(1) / "summary.json", "{\"m\": ");
  fs::remove_all(s.job_dir(2));
  std::vector<std::string> warnings;
  const auto table = sw::build_results(s, &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("0001"), std::string::npos) << warnings[0];
  const std::size_t m = table.column("m"), st = table.column("status");
  EXPECT_EQ(table.rows[0][m], "");
  EXPECT_EQ(table.rows[1][m], "");
  EXPECT_EQ(table.rows[2][st], "missing");
  EXPECT_EQ(table.rows[3][m], "10");
}

// CSV cells with commas, quotes or newlines are quoted with doubled quotes (RFC
// 4180).
TEST(SweepResults, CsvQuoting) {
  EXPECT_EQ(sw::to_csv({"a", "b"}, {{"x,y", "say \"hi\""}, {"plain", "two\nlines"}}),
            "a,b\n\"x,y\",\"say \"\"hi\"\"\"\nplain,\"two\nlines\"\n");
}

// Names with commas and quotes (a swept value, a string in summary.json) are quoted in the
// results.csv and summary.csv that collect() writes, and a null number is an empty cell.
TEST(SweepResults, CollectQuotesNamesInTables) {
  TempDir t;
  const auto cfg = sweeptest::fake_config(t.path);
  const sw::SweepSpec spec = sw::spec_from_args(cfg, {"fake.a=\"a,b\",plain", "seed=range(0,2)"});
  sw::Sweep s = sw::make_sweep(spec, t.path / "out", "/bin/true");
  fs::create_directories(s.root);
  for (std::size_t i = 0; i < s.jobs.size(); ++i) {
    sw::RunStatus st;
    st.status = "ok";
    st.exit_code = 0;
    sw::write_status(s.job_dir(i), st);
    write(s.job_dir(i) / "summary.json", R"({"event": "cup, \"toppled\"", "m": 0.3, "gap": null})");
  }
  sw::CollectOptions no_plots;
  no_plots.plots = false;
  sw::collect(s, no_plots);
  const std::string results = sweeptest::read_text(s.root / "results.csv");
  EXPECT_NE(results.find(",\"\"\"a,b\"\"\","), std::string::npos) << results;
  EXPECT_NE(results.find(",\"cup, \"\"toppled\"\"\",0.3,\n"), std::string::npos) << results;
  const std::string summary = sweeptest::read_text(s.root / "summary.csv");
  EXPECT_NE(summary.find("\n\"\"\"a,b\"\"\",m,2,2,0.3,0,0.3,0.3\n"), std::string::npos) << summary;
}

// collect() writes results.csv, summary.csv and index.html, and a plot per
// metric when matplotlib is there (a warning naming the package when it is
// not).
TEST(SweepResults, CollectWritesTablesPlotsAndPage) {
  TempDir t;
  const sw::Sweep s = hand_sweep(t.path);
  const auto rep = sw::collect(s);
  EXPECT_EQ(rep.jobs, 6u);
  EXPECT_EQ(rep.ok, 5u);
  EXPECT_EQ(rep.failed, 1u);
  const auto rows = sweeptest::csv(s.root / "results.csv");
  ASSERT_EQ(rows.size(), 7u);
  EXPECT_EQ(rows[0][0], "job");
  const auto summary = sweeptest::csv(s.root / "summary.csv");
  EXPECT_EQ(summary[0][0], "a");
  const std::string html = sweeptest::read_text(s.root / "index.html");
  EXPECT_NE(html.find("<td class=\"st-failed\">failed</td>"), std::string::npos);
  const bool have_mpl =
      skillab::run_capture({"/usr/bin/python3", "-c", "import matplotlib"}, nullptr) == 0;
  if (have_mpl) {
    // No plot_metrics: the headline numbers that exist (here wall_seconds and a skill success
    // rate).
    EXPECT_EQ(rep.plots, (std::vector<std::string>{"plots/skills.0.success_rate.png",
                                                   "plots/wall_seconds.png"}));
    EXPECT_NE(html.find("plots/wall_seconds.png"), std::string::npos);
    EXPECT_TRUE(rep.warnings.empty()) << rep.warnings.front();
    sw::Sweep named = s;
    named.plot_metrics = {"m", "fl*"};
    EXPECT_EQ(sw::collect(named).plots,
              (std::vector<std::string>{"plots/flag.png", "plots/m.png"}));
  } else {
    ASSERT_FALSE(rep.warnings.empty());
    EXPECT_NE(rep.warnings[0].find("matplotlib"), std::string::npos);
  }
}

// plot_metrics globs match within one key of a dotted path.
TEST(SweepResults, GlobsStayWithinOneKey) {
  EXPECT_TRUE(sw::glob_match("skills.*.success_rate", "skills.0.success_rate"));
  EXPECT_TRUE(sw::glob_match("skills.?.success_rate", "skills.3.success_rate"));
  EXPECT_FALSE(sw::glob_match("skills.*.success_rate", "skills.0.labels.x.success_rate"));
  EXPECT_FALSE(sw::glob_match("*agreement", "abstractions.0.agreement"));
  EXPECT_TRUE(sw::glob_match("*.*.agreement", "abstractions.0.agreement"));
  EXPECT_TRUE(sw::glob_match("wall_seconds", "wall_seconds"));
}
