// Sweep specs: every form (command line, YAML grid, zip, seeds) expands to the
// expected runs in a stable order, the command line and a YAML file give the
// same runs, and malformed specs fail with a location.
#include <gtest/gtest.h>

#include "skillab/config.hpp"
#include "skillab/sweep/spec.hpp"
#include "test_util.hpp"

namespace sw = skillab::sweep;
using sweeptest::TempDir;
using sweeptest::write;

namespace {

std::vector<std::string> values_of(const std::string& v) {
  bool sweep = false;
  return sw::sweep_values(v, "k=" + v, &sweep);
}

std::vector<std::vector<std::string>> overrides_of(const std::vector<sw::Job>& jobs) {
  std::vector<std::vector<std::string>> o;
  for (const auto& j : jobs) o.push_back(j.overrides);
  return o;
}

}  // namespace

// Comma lists split at top-level commas only; brackets, braces and quotes keep
// theirs.
TEST(SweepValues, SplitsTopLevelCommas) {
  bool sweep = true;
  EXPECT_EQ(sw::sweep_values("0.2", "k=0.2", &sweep), std::vector<std::string>{"0.2"});
  EXPECT_FALSE(sweep);
  EXPECT_EQ(sw::sweep_values("0.2,0.3, 0.4", "k", &sweep),
            (std::vector<std::string>{"0.2", "0.3", "0.4"}));
  EXPECT_TRUE(sweep);
  EXPECT_EQ(values_of("[1, 2],[3,4]"), (std::vector<std::string>{"[1, 2]", "[3,4]"}));
  EXPECT_EQ(values_of("{a: 1, b: 2}"), (std::vector<std::string>{"{a: 1, b: 2}"}));
  EXPECT_EQ(values_of("\"a,b\""), (std::vector<std::string>{"\"a,b\""}));
  EXPECT_EQ(values_of("\"a,b\",c"), (std::vector<std::string>{"\"a,b\"", "c"}));
  EXPECT_EQ(values_of("choice(incsfa, batch_sfa)"),
            (std::vector<std::string>{"incsfa", "batch_sfa"}));
  EXPECT_THROW(values_of("1,,2"), skillab::ConfigError);
}

// range() follows Python and Hydra: stop excluded, one to three arguments,
// float steps, negative steps.
TEST(SweepValues, Ranges) {
  EXPECT_EQ(values_of("range(0,4)"), (std::vector<std::string>{"0", "1", "2", "3"}));
  EXPECT_EQ(values_of("range(3)"), (std::vector<std::string>{"0", "1", "2"}));
  EXPECT_EQ(values_of("range(1, 10, 4)"), (std::vector<std::string>{"1", "5", "9"}));
  EXPECT_EQ(values_of("range(5, 0, -2)"), (std::vector<std::string>{"5", "3", "1"}));
  EXPECT_EQ(values_of("range(0.1, 0.45, 0.1)"),
            (std::vector<std::string>{"0.1", "0.2", "0.3", "0.4"}));
  bool sweep = false;
  EXPECT_EQ(sw::sweep_values("range(7,8)", "k", &sweep), std::vector<std::string>{"7"});
  EXPECT_TRUE(sweep) << "range() is a sweep axis even with one value";
  EXPECT_THROW(values_of("range(3, 3)"), skillab::ConfigError);
  EXPECT_THROW(values_of("range(0, 3, 0)"), skillab::ConfigError);
  EXPECT_THROW(values_of("range(a)"), skillab::ConfigError);
  EXPECT_THROW(values_of("glob(*)"), skillab::ConfigError);
}

// The command-line form: plain overrides go to every run, swept ones make the
// Cartesian product with the first swept key slowest; jobs are numbered in that
// order with zero-padded directory names.
TEST(SweepSpec, CommandLineProductOrder) {
  TempDir t;
  const auto cfg = sweeptest::fake_config(t.path);
  const sw::SweepSpec s =
      sw::spec_from_args(cfg, {"curiosity.delta=0.2,0.3,0.4", "simulator=grid", "seed=range(0,2)"});
  EXPECT_EQ(s.common, std::vector<std::string>{"simulator=grid"});
  ASSERT_EQ(s.axes.size(), 2u);
  const auto jobs = sw::expand(s);
  ASSERT_EQ(jobs.size(), 6u);
  const std::vector<std::vector<std::string>> want = {
      {"simulator=grid", "curiosity.delta=0.2", "seed=0"},
      {"simulator=grid", "curiosity.delta=0.2", "seed=1"},
      {"simulator=grid", "curiosity.delta=0.3", "seed=0"},
      {"simulator=grid", "curiosity.delta=0.3", "seed=1"},
      {"simulator=grid", "curiosity.delta=0.4", "seed=0"},
      {"simulator=grid", "curiosity.delta=0.4", "seed=1"}};
  EXPECT_EQ(overrides_of(jobs), want);
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    EXPECT_EQ(jobs[i].index, i);
    EXPECT_EQ(jobs[i].dir, "000" + std::to_string(i));
  }
  EXPECT_EQ(jobs[3].values, (std::vector<std::pair<std::string, std::string>>{
                                {"curiosity.delta", "0.3"}, {"seed", "1"}}));
  EXPECT_EQ(sw::job_dir_name(7, 8), "0007");
  EXPECT_EQ(sw::job_dir_name(12345, 20000), "12345");
  EXPECT_EQ(sw::job_dir_name(5, 20000), "00005");
}

// A YAML spec with grid, seeds and common overrides (list or map) gives exactly
// the runs of the equivalent command line, and the same default name on every
// expansion.
TEST(SweepSpec, YamlEqualsCommandLine) {
  TempDir t;
  sweeptest::fake_config(t.path);
  write(t.path / "specs" / "s.yaml",
        "base: ../fake.yaml\n"
        "overrides: [simulator=grid, renderer=sketch]\n"
        "grid:\n  curiosity.delta: [0.2, 0.3, 0.4]\n  encoder: incsfa,batch_sfa\n"
        "seeds: range(0, 3)\n");
  write(t.path / "specs" / "m.yaml",
        "base: ../fake.yaml\n"
        "overrides: {simulator: grid, renderer: sketch}\n"
        "grid:\n  curiosity.delta: range(0.2, 0.45, 0.1)\n  encoder: [incsfa, "
        "batch_sfa]\n"
        "seeds: 3\n");
  const sw::SweepSpec y = sw::spec_from_args(t.path / "specs" / "s.yaml", {});
  const sw::SweepSpec m = sw::spec_from_args(t.path / "specs" / "m.yaml", {});
  const sw::SweepSpec c = sw::spec_from_args(
      t.path / "fake.yaml", {"simulator=grid", "renderer=sketch", "curiosity.delta=0.2,0.3,0.4",
                             "encoder=incsfa,batch_sfa", "seed=range(0,3)"});
  EXPECT_EQ(y.base, c.base);
  EXPECT_EQ(sw::job_count(y), 18u);
  EXPECT_EQ(overrides_of(sw::expand(y)), overrides_of(sw::expand(c)));
  EXPECT_EQ(overrides_of(sw::expand(m)), overrides_of(sw::expand(c)));
  EXPECT_EQ(sw::default_name(y), "s");
  EXPECT_EQ(
      sw::default_name(c),
      sw::default_name(sw::spec_from_args(
          t.path / "fake.yaml", {"simulator=grid", "renderer=sketch", "curiosity.delta=0.2,0.3,0.4",
                                 "encoder=incsfa,batch_sfa", "seed=range(0,3)"})));
  EXPECT_NE(sw::default_name(c),
            sw::default_name(sw::spec_from_args(t.path / "fake.yaml", {"a=1,2"})));
  EXPECT_EQ(sw::default_name(c).rfind("fake-", 0), 0u);
}

// zip: lists that go together form one axis (their values change together),
// placed after the grid axes and before the seeds; several zip groups are
// several axes.
TEST(SweepSpec, ZipGroups) {
  TempDir t;
  sweeptest::fake_config(t.path);
  write(t.path / "z.yaml",
        "base: fake.yaml\n"
        "zip:\n  - {encoder: [incsfa, batch_sfa], "
        "+encoder.dim: [1, 2]}\n  - {learner: [lspi, vi]}\n"
        "grid: {a.b: [x, y]}\n"
        "seeds: [7]\n");
  const sw::SweepSpec s = sw::load_spec(t.path / "z.yaml");
  ASSERT_EQ(s.axes.size(), 4u);
  const auto jobs = sw::expand(s);
  ASSERT_EQ(jobs.size(), 8u);
  EXPECT_EQ(jobs[0].overrides,
            (std::vector<std::string>{"a.b=x", "encoder=incsfa", "+encoder.dim=1", "learner=lspi",
                                      "seed=7"}));
  EXPECT_EQ(jobs[1].overrides,
            (std::vector<std::string>{"a.b=x", "encoder=incsfa", "+encoder.dim=1", "learner=vi",
                                      "seed=7"}));
  EXPECT_EQ(jobs[2].overrides,
            (std::vector<std::string>{"a.b=x", "encoder=batch_sfa", "+encoder.dim=2",
                                      "learner=lspi", "seed=7"}));
  EXPECT_EQ(jobs[7].overrides,
            (std::vector<std::string>{"a.b=y", "encoder=batch_sfa", "+encoder.dim=2", "learner=vi",
                                      "seed=7"}));
  const sw::Sweep sweep = sw::make_sweep(s, t.path / "out", "/bin/true");
  EXPECT_EQ(sweep.params,
            (std::vector<std::string>{"a.b", "encoder", "encoder.dim", "learner", "seed"}));
  EXPECT_EQ(sweep.seed_param, "seed");
  EXPECT_NE(sw::describe(sweep).find("(a.b 2 x encoder+encoder.dim 2 x learner 2 x seed 1)"),
            std::string::npos)
      << sw::describe(sweep);
}

// Command-line arguments refine a spec file: a swept key replaces the file's
// axis in place, a plain value fixes an axis, a new axis goes last; keys inside
// a zip group cannot be changed that way.
TEST(SweepSpec, CommandLineRefinesFile) {
  TempDir t;
  sweeptest::fake_config(t.path);
  write(t.path / "s.yaml",
        "base: fake.yaml\noverrides: [x=1]\ngrid: {a: [1, "
        "2], b: [3, 4]}\nzip: {c: [5], d: [6]}\n");
  sw::SweepSpec s = sw::load_spec(t.path / "s.yaml");
  sw::apply_cli(s, {"a=7,8,9", "b=3", "x=2", "seed=range(0,2)"});
  const auto jobs = sw::expand(s);
  ASSERT_EQ(jobs.size(), 6u);
  EXPECT_EQ(jobs[0].overrides,
            (std::vector<std::string>{"x=2", "b=3", "a=7", "c=5", "d=6", "seed=0"}));
  EXPECT_EQ(jobs[5].overrides,
            (std::vector<std::string>{"x=2", "b=3", "a=9", "c=5", "d=6", "seed=1"}));
  EXPECT_THROW(sw::apply_cli(s, {"c=1,2"}), skillab::ConfigError);
  EXPECT_THROW(sw::apply_cli(s, {"a=range(2,2)"}), skillab::ConfigError);
}

// Malformed spec files fail with the file and line of the fault and a
// suggestion for a misspelt key.
TEST(SweepSpec, RejectsMalformedFiles) {
  TempDir t;
  sweeptest::fake_config(t.path);
  auto error_of = [&](const std::string& text) -> std::string {
    write(t.path / "bad.yaml", text);
    try {
      sw::load_spec(t.path / "bad.yaml");
    } catch (const skillab::ConfigError& e) {
      return e.what();
    }
    return "";
  };
  std::string e = error_of("base: fake.yaml\ngird: {a: [1]}\n");
  EXPECT_NE(e.find("bad.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'grid'"), std::string::npos) << e;
  e = error_of("base: fake.yaml\nzip: {a: [1, 2], b: [1]}\n");
  EXPECT_NE(e.find("same length"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.yaml:2"), std::string::npos) << e;
  e = error_of("base: nowhere.yaml\ngrid: {a: [1]}\n");
  EXPECT_NE(e.find("not found"), std::string::npos) << e;
  e = error_of("grid: {a: [1]}\n");
  EXPECT_NE(e.find("needs 'base"), std::string::npos) << e;
  e = error_of("base: fake.yaml\ngrid: {a: []}\n");
  EXPECT_NE(e.find("no values"), std::string::npos) << e;
  e = error_of("base: fake.yaml\noverrides: [a=1]\ngrid: {a: [1, 2]}\n");
  EXPECT_NE(e.find("more than once"), std::string::npos) << e;
  e = error_of("base: fake.yaml\nresources: {partiton: x}\n");
  EXPECT_NE(e.find("did you mean 'partition'"), std::string::npos) << e;
  EXPECT_TRUE(sw::is_spec_file(t.path / "bad.yaml"));
  EXPECT_FALSE(sw::is_spec_file(t.path / "fake.yaml"));
}

// The manifest stores everything a Slurm task or a later --collect needs and
// reads back equal.
TEST(SweepSpec, ManifestRoundTrips) {
  TempDir t;
  const auto cfg = sweeptest::fake_config(t.path);
  sw::SweepSpec spec = sw::spec_from_args(cfg, {"a=1,2", "b=x", "seed=range(0,2)"});
  spec.resources.partition = "short";
  spec.resources.cpus_per_task = 2;
  spec.resources.extra = {"--exclusive"};
  spec.plot_metrics = {"score"};
  const sw::Sweep s = sw::make_sweep(spec, t.path / "out", "/bin/true");
  EXPECT_EQ(s.root, fs::weakly_canonical(t.path / "out") / s.name);
  const sw::Sweep r =
      sw::Sweep::from_json(skillab::parse_json(skillab::dump_json(s.to_json())), s.root);
  EXPECT_EQ(r.to_json().dump(), s.to_json().dump());
  EXPECT_EQ(r.jobs.size(), 4u);
  EXPECT_EQ(r.jobs[3].overrides, (std::vector<std::string>{"b=x", "a=2", "seed=1"}));
  EXPECT_EQ(r.resources.partition, "short");
  EXPECT_EQ(r.resources.cpus_per_task, 2);
  EXPECT_EQ(r.resources.extra, std::vector<std::string>{"--exclusive"});
}

// The sweep specs shipped in configs/sweeps/ parse and expand to the runs their comments promise.
TEST(SweepSpec, ShippedSpecsExpand) {
  const fs::path dir = fs::path(SKILLAB_SOURCE_DIR) / "configs" / "sweeps";
  const sw::SweepSpec td = sw::load_spec(dir / "topple_seeds_delta.yaml");
  EXPECT_EQ(td.base.filename(), "topple.yaml");
  const auto tj = sw::expand(td);
  ASSERT_EQ(tj.size(), 30u);
  EXPECT_EQ(tj[0].overrides, (std::vector<std::string>{"curiosity.delta=0.2", "seed=0"}));
  EXPECT_EQ(tj[29].overrides, (std::vector<std::string>{"curiosity.delta=0.4", "seed=9"}));
  EXPECT_EQ(td.resources.time, "02:00:00");
  const sw::SweepSpec c = sw::load_spec(dir / "components.yaml");
  const auto cj = sw::expand(c);
  ASSERT_EQ(cj.size(), 24u);
  EXPECT_EQ(cj[0].overrides, (std::vector<std::string>{"simulator=grid", "renderer=sketch",
                                                       "roadmap=grid_trm", "encoder=incsfa",
                                                       "clusterer=roc", "learner=lspi", "seed=0"}));
  EXPECT_EQ(cj[23].overrides,
            (std::vector<std::string>{"simulator=grid", "renderer=sketch", "roadmap=grid_trm",
                                      "encoder=batch_sfa", "clusterer=online_kmeans",
                                      "learner=value_iteration", "seed=2"}));
}

// A range whose span is too large for an integer (found by fuzz_sweep) is a clear error.
TEST(SweepValues, HugeRangesAreErrors) {
  for (const char* v : {"range(0, 1e30)", "range(-1e308, 1e308, 1)"}) {
    try {
      values_of(v);
      ADD_FAILURE() << v << " did not throw";
    } catch (const skillab::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("more than 100000 values"), std::string::npos)
          << e.what();
    }
  }
}

// A grid of more than kMaxJobs jobs (found by fuzz_sweep: it allocated them all, or its count
// wrapped around) is a clear error naming the axes' sizes.
TEST(SweepSpec, TooManyJobsIsAnError) {
  sw::SweepSpec s;
  for (int k = 0; k < 4; ++k) {
    sw::Axis a;
    a.keys = {"k" + std::to_string(k)};
    a.prefixes = {""};
    a.values.assign(100000, {"0"});
    s.axes.push_back(a);
    if (k < 1) {
      EXPECT_EQ(sw::job_count(s), 100000u);
    }
  }
  try {
    sw::expand(s);
    ADD_FAILURE() << "expand() did not throw";
  } catch (const skillab::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 1000000 jobs"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("100000 x 100000 x 100000 x 100000"), std::string::npos)
        << e.what();
  }
}
