// End-to-end runs of the experiments on the grid world (simulator=grid renderer=sketch
// roadmap=grid_trm), and of the main job on the Bullet world, through the real `skillab` program,
// checked against the ground truth in each run's summary.json.
#include <gtest/gtest.h>

#include <sstream>

#include <sys/wait.h>
#include <unistd.h>
#include "support.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "skillab/json.hpp"
#include "skillab/npy.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kGrid = "simulator=grid renderer=sketch roadmap=grid_trm";

using skillab::test::skillab_binary;

std::string experiment(const std::string& name) {
  return std::string(SKILLAB_SOURCE_DIR) + "/configs/experiment/" + name + ".yaml";
}

struct Result {
  int exit_code = -1;
  std::string output;
};

Result run(const std::string& args) {
  Result r;
  const std::string cmd = skillab_binary().string() + " " + args;
  const auto sh = skillab::test::run_shell(cmd);
  r.output = sh.output;
  r.exit_code = sh.exit_code;
  return r;
}

// A run directory shared by the tests of this file (removed at the end).
struct Dirs {
  skillab::test::TempDir tmp{"skillab-e2e"};
  fs::path root = tmp.path;
};
Dirs& dirs() {
  static Dirs d;
  return d;
}

skillab::json summary(const fs::path& run) { return skillab::load_json(run / "summary.json"); }

// A number of summary.json (null, a value not measured, is NaN).
double num(const skillab::json& n, const char* key) { return skillab::number_or_nan(n.at(key)); }
// A string of summary.json, or another value's JSON text ("true").
std::string str(const skillab::json& n, const char* key) {
  const auto& v = n.at(key);
  return v.is_string() ? v.get<std::string>() : v.dump();
}

// The topple run of the grid world, made once and shared by the tests that need it.
const fs::path& topple_run() {
  static fs::path out;
  if (out.empty()) {
    out = dirs().root / "topple";
    const Result r = run("run " + experiment("topple") + " " + kGrid +
                         " output.figures=false --out " + out.string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
  }
  return out;
}

// Every file two runs wrote is the same, apart from what says how the run was made (the config,
// the overrides, the log, the report, the lock naming the process) and the summary's times: the
// CSVs, the saved abstractions and skills byte for byte, summary.json without its "totals".
void expect_same_run(const fs::path& a, const fs::path& b) {
  std::size_t compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    const std::string name = rel.filename().string();
    if (name == "run.log" || name == "config.yaml" || name == "overrides.yaml" ||
        name == "report.html" || name == "run.lock" || *rel.begin() == "figures")
      continue;
    ASSERT_TRUE(fs::exists(b / rel)) << rel;
    if (name == "summary.json") {
      skillab::json sa = summary(a), sb = summary(b);
      sa.erase("totals");
      sb.erase("totals");
      EXPECT_EQ(sa, sb) << "summary.json differs";
    } else {
      EXPECT_TRUE(skillab::test::read_text(e.path()) == skillab::test::read_text(b / rel))
          << rel << " differs";
    }
    ++compared;
  }
  EXPECT_GE(compared, 5u);
}

}  // namespace

// Experiment 1's outcome in a run's summary: one abstraction, matched to cup_toppled at ≥ 0.9 and
// ≥ 0.1 above the pose-only baseline, and a topple skill at ≥ 80 % and at least twice the random
// walk's success rate.
void expect_topple_learned(const skillab::json& s) {
  const auto& abs = s.at("abstractions");
  ASSERT_EQ(abs.size(), 1u);
  EXPECT_EQ(str(abs[0], "matched_label"), "cup_toppled");
  EXPECT_GE(num(abs[0], "agreement"), 0.9);
  EXPECT_GE(num(abs[0], "agreement"), num(abs[0], "pose_only") + 0.1);
  const auto& skills = s.at("skills");
  ASSERT_EQ(skills.size(), 1u);
  EXPECT_GE(num(skills[0], "success_rate"), 0.8);
  EXPECT_GE(num(skills[0], "success_rate"), 2 * num(skills[0], "random_walk_success_rate"));
}

// `threads: 2` draws the frames on a second thread while the world steps; the run is the same bit
// for bit as with one thread (grid world: Experiment 1, and Experiment 2 from it).
TEST(EndToEnd, ThreadsDoNotChangeTheRun) {
  for (const char* name : {"topple", "grasp"}) {
    fs::path out[2];
    for (int k = 0; k < 2; ++k) {
      out[k] = dirs().root / (std::string(name) + "_threads" + std::to_string(k + 1));
      const std::string load =
          std::string(name) == "grasp" ? " abstractions.load=" + topple_run().string() : "";
      const Result r = run("run " + experiment(name) + " " + kGrid + load +
                           " output.figures=false threads=" + std::to_string(k + 1) + " --out " +
                           out[k].string());
      ASSERT_EQ(r.exit_code, 0) << r.output;
      EXPECT_EQ(num(summary(out[k]).at("totals"), "threads"), k + 1);
    }
    expect_same_run(out[0], out[1]);
  }
}

// Experiment 1 on the grid world: the topple abstraction and skill are learned, and every run
// output is written.
TEST(EndToEnd, ToppleOnTheGridWorld) {
  const fs::path& out = topple_run();
  for (const char* f :
       {"config.yaml", "overrides.yaml", "run.log", "metrics.csv", "samples.csv", "summary.json",
        "report.html", "abstractions/abstraction_1/abstraction.json", "skills/skill_1/skill.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const skillab::json s = summary(out);
  expect_topple_learned(s);
  const auto* totals = &s.at("totals");
  EXPECT_GT(num(*totals, "samples_per_second"), 0);
  EXPECT_GT(num(*totals, "peak_rss_mb"), 0);
}

// A run that finds no abstraction says so and builds no skill on noise: on the grid world with
// a freezing rule that cannot be met (min_samples = max_samples and both halves of the output
// required at 50 %), nothing freezes, summary.json's outcome and the report say so, and the run
// still succeeds.
TEST(EndToEnd, NoAbstractionFoundIsReported) {
  const fs::path out = dirs().root / "nothing";
  const Result r = run("run " + experiment("topple") + " " + kGrid +
                       " curiosity.max_samples=2000 curiosity.min_samples=2000 "
                       "curiosity.min_share=0.5 output.figures=false --no-progress --out " +
                       out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const skillab::json s = summary(out);
  EXPECT_EQ(s.at("abstractions").size(), 0u);
  EXPECT_EQ(s.at("skills").size(), 0u);
  EXPECT_EQ(str(s, "outcome").rfind("No abstraction was found", 0), 0u) << str(s, "outcome");
  std::ifstream report(out / "report.html");
  const std::string html((std::istreambuf_iterator<char>(report)), {});
  EXPECT_NE(html.find("No abstraction was found"), std::string::npos);
}

#ifdef SKILLAB_HAVE_BULLET_WORLD
// The README's main job: Experiment 1 on the default plugins (Bullet humanoid, OSMesa, xNES
// roadmap, IncSFA, ROC, LSPI), default seed, learns the topple abstraction and skill within 300 MB
// (its figures: docs/results/topple_bullet_dev.md, seed 0); the bounds leave room for another
// CPU's floating point. Run with one and two threads (frames drawn on
// a second thread while the physics steps): the two runs are the same bit for bit.
TEST(EndToEnd, ToppleOnTheBulletWorld) {
  fs::path out[2];
  for (int k = 0; k < 2; ++k) {
    out[k] = dirs().root / ("topple_bullet_threads" + std::to_string(k + 1));
    const Result r = run("run " + experiment("topple") + " output.figures=false threads=" +
                         std::to_string(k + 1) + " --no-progress --out " + out[k].string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const skillab::json s = summary(out[1]);
  expect_topple_learned(s);
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
  // The memory bound is the program's own; a sanitizer's shadow memory and quarantine are not.
  EXPECT_LT(num(s.at("totals"), "peak_rss_mb"), 300);
#endif
  expect_same_run(out[0], out[1]);
}
#endif

// Experiment 2 from the topple run: the random walk, the topple abstraction's option, is not
// explored again, the topple abstraction gates toppling, and the new abstraction is not another
// topple detector.
TEST(EndToEnd, GraspStartsFromTheToppleRun) {
  const fs::path out = dirs().root / "grasp";
  const Result r = run("run " + experiment("grasp") + " " + kGrid + " abstractions.load=" +
                       topple_run().string() + " output.figures=false --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const skillab::json s = summary(out);
  const auto& abs = s.at("abstractions");
  ASSERT_GE(abs.size(), 1u);
  EXPECT_EQ(str(abs[0], "loaded"), "true");
  EXPECT_EQ(str(abs[0], "matched_label"), "cup_toppled");
  EXPECT_EQ(num(abs[0], "gated_windows"), 0);  // no window gate by default
  // The random walk is assigned to the loaded topple abstraction: only explore_cup runs.
  for (const auto& o : s.at("options"))
    EXPECT_EQ(num(o, "iterations") > 0, str(o, "name") == "explore_cup") << str(o, "name");
  // explore_cup is made from the topple skill: its centre is where that skill found its reward,
  // the cup's home cell in the grid world's config, (2, 2), which the robot was not told.
  for (const auto& o : s.at("options"))
    if (str(o, "name") == "explore_cup") {
      EXPECT_EQ(str(o, "kind"), "skill_biased_explore");
      EXPECT_EQ(o.at("center"), skillab::json::parse("[2, 2]"));
    }
  // No new module re-encodes toppling: its agreement with cup_toppled stays below 0.9 or within 0.1
  // of the pose-only baseline.
  for (std::size_t i = 1; i < abs.size(); ++i) {
    const auto* t = &abs[i].at("labels").at("cup_toppled");
    const bool encodes =
        num(*t, "agreement") >= 0.9 && num(*t, "agreement") >= num(*t, "pose_only") + 0.1;
    EXPECT_FALSE(encodes) << "abstraction " << i + 1 << " re-encodes toppling";
  }
}

// Loading the topple abstraction into the topple experiment leaves nothing to explore (its only
// option is assigned to it): the run explores nothing (no curiosity iteration, metrics.csv holds
// its header alone), and still evaluates it and reports it in report.html as loaded.
TEST(EndToEnd, ReloadedAbstractionIsEvaluatedWithoutExploring) {
  const fs::path out = dirs().root / "reload";
  const Result r = run("run " + experiment("topple") + " " + kGrid + " abstractions.load=" +
                       topple_run().string() + " output.figures=false --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const skillab::json s = summary(out);
  EXPECT_EQ(num(s.at("totals"), "iterations"), 0);
  EXPECT_EQ(skillab::test::read_csv(out / "metrics.csv").size(), 1u);  // the header only
  const auto& abs = s.at("abstractions");
  ASSERT_EQ(abs.size(), 1u);
  EXPECT_EQ(str(abs[0], "loaded"), "true");
  EXPECT_EQ(str(abs[0], "matched_label"), "cup_toppled");
  EXPECT_GE(num(abs[0], "agreement"), 0.9);
  // The report's abstraction row: id 1, what it encodes, its agreement as summary.json has it
  // (three decimals), and loaded.
  const std::string html = skillab::test::read_text(out / "report.html");
  const std::size_t table = html.find("<h2>Abstractions</h2>");
  ASSERT_NE(table, std::string::npos) << html;
  const std::size_t row = html.find("<tr><td>1</td>", table);
  ASSERT_NE(row, std::string::npos) << html.substr(table, 2000);
  const std::string line = html.substr(row, html.find("</tr>", row) - row);
  char agreement[16];
  std::snprintf(agreement, sizeof agreement, "<b>%.3f</b>", num(abs[0], "agreement"));
  EXPECT_NE(line.find("(cup_toppled)"), std::string::npos) << line;
  EXPECT_NE(line.find(agreement), std::string::npos) << agreement << " in " << line;
  EXPECT_EQ(line.substr(line.rfind("<td>")), "<td>true</td>") << line;
}

// The curious run (three options with the noise stream, from nothing), its first stage: the first
// module frozen is the topple abstraction, on the random walk, and the noise stream is never
// frozen; then a second module on explore_cup, and neither unlearnable stream (the noise and the
// robot's own frames in random order) takes a quarter of the iterations after the first freeze.
TEST(EndToEnd, CuriousLearnsToppleFirstAndNeverFreezesTheNoise) {
  const fs::path out = dirs().root / "curious";
  const Result r = run("run " + experiment("curious") + " " + kGrid +
                       " output.figures=false --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const skillab::json s = summary(out);
  const auto& abs = s.at("abstractions");
  ASSERT_GE(abs.size(), 1u);
  EXPECT_EQ(str(abs[0], "option"), "random_walk");
  EXPECT_EQ(str(abs[0], "matched_label"), "cup_toppled");
  EXPECT_GE(num(abs[0], "agreement"), 0.9);
  EXPECT_GE(num(abs[0], "agreement"), num(abs[0], "pose_only") + 0.1);
  for (const auto& a : abs) {
    EXPECT_NE(str(a, "option"), "static");
    EXPECT_NE(str(a, "option"), "replay");
  }
  // The loop moves on: a second module freezes on explore_cup, and the evaluation names it for
  // what it is on that stream, the cup away from its home (grasped or toppled), in words too.
  ASSERT_EQ(abs.size(), 2u);
  EXPECT_EQ(str(abs[1], "option"), "explore_cup");
  EXPECT_EQ(str(abs[1], "matched_label"), "cup_toppled|cup_grasped");
  EXPECT_EQ(str(abs[1], "encodes"), "cup away from home");
  // Neither unlearnable stream takes a run after the first freeze (it took 86-94 % when a window
  // gate called every stream explained and every reward was 0).
  std::ifstream m(out / "metrics.csv");
  std::string line;
  std::getline(m, line);
  const std::int64_t first = static_cast<std::int64_t>(num(abs[0], "iteration_frozen"));
  std::map<std::string, int> after;
  int total = 0;
  while (std::getline(m, line)) {
    std::stringstream row(line);
    std::string it, option, name;
    std::getline(row, it, ',');
    std::getline(row, option, ',');
    std::getline(row, name, ',');
    if (std::stoll(it) <= first) continue;
    ++after[name];
    ++total;
  }
  ASSERT_GT(total, 0);
  EXPECT_LT(after["static"], total / 4) << after["static"] << " of " << total;
  EXPECT_LT(after["replay"], total / 4) << after["replay"] << " of " << total;
  EXPECT_GT(after["explore_cup"], total / 2) << after["explore_cup"] << " of " << total;
}

// The information test refuses a copy of a known abstraction when told to count the robot's
// abstractions as known: on explore_cup the topple module reads a held cup as away too, so a
// "cup away from home" candidate there adds nothing to it, and is replaced instead of frozen.
TEST(EndToEnd, InformationTestRefusesACopyOfAKnownAbstraction) {
  const fs::path out = dirs().root / "curious-copies";
  const Result r = run("run " + experiment("curious") + " " + kGrid +
                       " curiosity.information_given=abstractions curiosity.max_samples=40000"
                       " output.figures=false --out " +
                       out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const skillab::json s = summary(out);
  EXPECT_EQ(s.at("abstractions").size(), 1u);
  EXPECT_GE(s.at("totals").at("refused_candidates").get<int>(), 1) << r.output;
  EXPECT_NE(r.output.find("adds"), std::string::npos);
}

// Each component swaps by one override and the run still completes with one abstraction and its
// skill: the run names the swapped plugin as the one it loaded, and the state the swapped encoder
// or clusterer saved is that plugin's own (its format header names it).
TEST(EndToEnd, ComponentSwapsComplete) {
  struct Swap {
    std::string kind, plugin, state_file, state_tag;
  };
  for (const Swap& w : {Swap{"encoder", "batch_sfa", "encoder.bin", "skillab.encoder.batch_sfa"},
                        Swap{"clusterer", "online_kmeans", "clusterer.bin", "online_kmeans"},
                        Swap{"learner", "value_iteration", "", ""}}) {
    SCOPED_TRACE(w.kind + "=" + w.plugin);
    const fs::path out = dirs().root / ("swap-" + w.kind);
    const Result r =
        run("run " + experiment("topple") + " " + kGrid + " " + w.kind + "=" + w.plugin +
            " output.figures=false output.samples_csv=false --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const skillab::json s = summary(out);
    EXPECT_EQ(str(s.at("plugins"), w.kind.c_str()), w.plugin);
    ASSERT_EQ(s.at("abstractions").size(), 1u);
    EXPECT_EQ(s.at("skills").size(), 1u);
    if (!w.state_file.empty()) {
      const std::string state =
          skillab::test::read_text(out / "abstractions" / "abstraction_1" / w.state_file);
      EXPECT_NE(state.substr(0, 64).find(w.state_tag), std::string::npos) << w.state_file;
    }
  }
}

// A missing, corrupted or incompatible abstraction path is a config error (exit 2) before anything
// runs.
TEST(EndToEnd, BadAbstractionPathsExitTwo) {
  const fs::path base = dirs().root / "bad";
  Result r = run("run " + experiment("topple") + " " + kGrid + " abstractions.load=" +
                 (base / "nothing").string() + " --out " + (base / "r1").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(base / "r1" / "config.yaml"));

  // Corrupted: a copy of the topple run with a flipped byte in the encoder state.
  const fs::path copy = base / "corrupt";
  fs::create_directories(copy);
  fs::copy(topple_run() / "abstractions", copy / "abstractions", fs::copy_options::recursive);
  {
    std::fstream f(copy / "abstractions" / "abstraction_1" / "encoder.bin",
                   std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(40);
    f.put('\x7f');
  }
  r = run("run " + experiment("grasp") + " " + kGrid + " abstractions.load=" + copy.string() +
          " --out " + (base / "r2").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("corrupted"), std::string::npos) << r.output;

  // Incompatible: another image size, another encoder.
  r = run("run " + experiment("grasp") + " " + kGrid + " renderer.width=50 abstractions.load=" +
          topple_run().string() + " --out " + (base / "r3").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("images of"), std::string::npos) << r.output;
  r = run("run " + experiment("grasp") + " " + kGrid + " encoder=batch_sfa abstractions.load=" +
          topple_run().string() + " --out " + (base / "r4").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("encoder"), std::string::npos) << r.output;
}

// A skill_chunk_explore option made from the topple skill joins once that skill exists and runs
// it: nearly every one of its windows has the cup toppled at some step (the skill topples it),
// far more than the random walk's windows before it (measured: 0.99 against 0.68).
TEST(EndToEnd, SkillChunkOptionRunsTheSkill) {
  const fs::path out = dirs().root / "chunk";
  const Result r = run("run " + experiment("topple") + " " + kGrid +
                       " 'options=[{name: random_walk, kind: random_walk}, {name: chunk, kind: "
                       "skill_chunk_explore, skill: 1}]' curiosity.target_modules=2 "
                       "curiosity.max_samples=30000 output.figures=false --out " +
                       out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const skillab::json s = summary(out);
  const auto& opts = s.at("options");
  ASSERT_EQ(opts.size(), 2u);
  EXPECT_EQ(str(opts[1], "kind"), "skill_chunk_explore");
  EXPECT_GT(num(opts[1], "iterations"), 0);
  // Per option: windows (iterations) and those with the cup toppled at some step.
  const auto rows = skillab::test::read_csv(out / "samples.csv");
  ASSERT_FALSE(rows.empty());
  const std::vector<std::string>& header = rows[0];
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t phase = col("phase"), it = col("iteration"), opt = col("option"),
                    toppled = col("cup_toppled");
  ASSERT_LT(toppled, header.size());
  std::map<std::string, std::map<std::string, bool>> windows;  // option -> iteration -> toppled
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const std::vector<std::string>& f = rows[r];
    if (f.size() <= toppled || f[phase] != "curiosity") continue;
    bool& w = windows[f[opt]][f[it]];
    w = w || f[toppled] == "1";
  }
  auto share = [&](const std::string& o) {
    const auto& w = windows[o];
    double n = 0;
    for (const auto& [k, v] : w) n += v;
    return w.empty() ? 0.0 : n / static_cast<double>(w.size());
  };
  ASSERT_FALSE(windows["chunk"].empty());
  EXPECT_GE(share("chunk"), 0.9);
  EXPECT_GE(share("chunk"), share("random_walk") + 0.15);
}

// With figures on, the report shows what the robot saw: up to 4 frames of each feature state of the
// abstraction and the frames of one successful skill episode, saved as (frames, pixels) arrays of
// the run's image size with values in [0, 1], drawn as figures that report.html shows. The
// episode's last frame differs from its first (the cup toppled on the way).
TEST(EndToEnd, ReportShowsWhatTheRobotSaw) {
  const fs::path out = dirs().root / "views";
  const Result r =
      run("run " + experiment("topple") + " " + kGrid + " --no-progress --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const skillab::json s = summary(out);
  const auto& image = s.at("image");
  const std::size_t pixels = image.at("width").get<std::size_t>() *
                             image.at("height").get<std::size_t>() *
                             image.at("cameras").get<std::size_t>();
  auto in_range = [](const skillab::NpyArray& a) {
    return std::all_of(a.data.begin(), a.data.end(), [](double v) { return v >= 0 && v <= 1; });
  };
  for (int state = 0; state < 2; ++state) {
    const skillab::NpyArray a = skillab::read_npy(
        out / "abstractions/abstraction_1" / ("examples_state" + std::to_string(state) + ".npy"));
    EXPECT_GE(a.rows(), 1u);
    EXPECT_LE(a.rows(), 4u);
    EXPECT_EQ(a.shape[1], pixels);
    EXPECT_TRUE(in_range(a));
  }
  const skillab::NpyArray ep = skillab::read_npy(out / "skills/skill_1/episode.npy");
  EXPECT_GE(ep.rows(), 2u);
  EXPECT_LE(ep.rows(), static_cast<std::size_t>(num(s.at("skills")[0], "horizon")) + 1);
  EXPECT_EQ(ep.shape[1], pixels);
  EXPECT_TRUE(in_range(ep));
  double diff = 0.0;
  for (std::size_t j = 0; j < pixels; ++j) diff += std::abs(ep.at(ep.rows() - 1, j) - ep.at(0, j));
  EXPECT_GT(diff, 0.0);
  const std::string html = skillab::test::read_text(out / "report.html");
  for (const char* f : {"figures/abstraction_1_views.png", "figures/skill_1_episode.png"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
    EXPECT_NE(html.find(f), std::string::npos) << f;
  }
}

// report.html as a person sees it: headless Chromium (Debian's `chromium`, installed by
// `scripts/setup.sh --test-deps`) draws the grid-world report with its figures, and the picture
// holds the figures' plot lines (matplotlib's default blue, thousands of pixels); the same page
// with its figures folder removed shows none, so the count measures images the browser loaded.
// Skipped when Chromium is not installed.
TEST(EndToEnd, ReportRendersInABrowser) {
  if (!fs::exists("/usr/bin/chromium")) GTEST_SKIP() << "/usr/bin/chromium is not installed";
  const fs::path out = dirs().root / "browser";
  const Result r =
      run("run " + experiment("topple") + " " + kGrid + " --no-progress --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::is_directory(out / "figures"));
  // The page without its figures: a copy of report.html beside no figures folder.
  const fs::path bare = dirs().root / "browser_bare";
  fs::create_directories(bare);
  fs::copy_file(out / "report.html", bare / "report.html", fs::copy_options::overwrite_existing);
  auto blue_pixels = [](const fs::path& page) {
    const fs::path shot = page.parent_path() / "screenshot.png";
    const auto c = skillab::test::run_shell(
        "cd " + page.parent_path().string() +
        " && timeout 120 /usr/bin/chromium --headless --no-sandbox --disable-gpu "
        "--hide-scrollbars --window-size=1280,6000 --screenshot=" +
        shot.string() + " file://" + page.string() + " 2>&1");
    EXPECT_TRUE(fs::exists(shot)) << c.output;
    // Pixels within 40 of matplotlib's default line colour (31, 119, 180), counted with Python.
    const auto n = skillab::test::run_shell(
        "/usr/bin/python3 -c \"import matplotlib.image as m, numpy as np; "
        "a = m.imread('" +
        shot.string() +
        "')[..., :3] * 255; "
        "print(int((np.abs(a - [31, 119, 180]).max(axis=2) < 40).sum()))\"");
    EXPECT_EQ(n.exit_code, 0) << n.output;
    return std::atol(n.output.c_str());
  };
  const long with_figures = blue_pixels(out / "report.html");
  const long without = blue_pixels(bare / "report.html");
  EXPECT_GT(with_figures, 2000);
  EXPECT_LT(without, 50);
}
