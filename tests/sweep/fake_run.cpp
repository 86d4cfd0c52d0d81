// A stand-in for `skillab run` in the sweep tests: same command line (`run
// --out DIR [--no-progress] CONFIG overrides...`), real config composition (bad
// overrides fail with exit 2 as in skillab), and a summary.json whose numbers
// follow from the config, so tables can be checked by hand:
//   score = 10 * fake.a + seed,  samples = 100 * (seed + 1),
//   skills[0].success_rate = fake.b.
// fake.fail: exit 1; fake.crash: abort(); fake.sleep: seconds to sleep first; fake.hold: a file to
// wait on while it exists; fake.spin: seconds of busy computation first (a CPU-bound stand-in for
// benchmarks).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "skillab/compose.hpp"
#include "skillab/config.hpp"
#include "skillab/io.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] != "run") {
    std::fprintf(stderr, "usage: fake_run run --out DIR CONFIG [overrides]\n");
    return 2;
  }
  std::string out, config;
  std::vector<std::string> overrides;
  for (std::size_t i = 1; i < args.size(); ++i) {
    if (args[i] == "--out" && i + 1 < args.size())
      out = args[++i];
    else if (args[i] == "--no-progress")
      continue;
    else if (config.empty())
      config = args[i];
    else
      overrides.push_back(args[i]);
  }
  try {
    const skillab::ResolvedConfig rc = skillab::resolve_config(config, overrides);
    const skillab::ConfigNode& root = rc.root;
    auto num = [&](const char* path, double fallback) {
      const skillab::ConfigNode* n = root.at_path(path);
      return n ? n->as_double() : fallback;
    };
    auto flag = [&](const char* path) {
      const skillab::ConfigNode* n = root.at_path(path);
      return n && n->as_bool();
    };
    std::filesystem::create_directories(out);
    skillab::write_file_atomic(std::filesystem::path(out) / "config.yaml", root.to_yaml());
    std::string ov;
    for (const auto& o : overrides) ov += "- \"" + o + "\"\n";
    skillab::write_file_atomic(std::filesystem::path(out) / "overrides.yaml",
                               ov.empty() ? "[]\n" : ov);
    const double sleep_s = num("fake.sleep", 0);
    if (sleep_s > 0) ::usleep(static_cast<useconds_t>(sleep_s * 1e6));
    // fake.hold: a file; the run waits (up to 60 s) while it exists.
    if (const skillab::ConfigNode* hold = root.at_path("fake.hold"))
      for (int i = 0; i < 3000 && std::filesystem::exists(hold->as_string()); ++i) ::usleep(20'000);
    const double spin_s = num("fake.spin", 0);
    if (spin_s > 0) {  // CPU time, not wall time: a run slows down when the CPUs are shared
      const std::clock_t until = std::clock() + static_cast<std::clock_t>(spin_s * CLOCKS_PER_SEC);
      volatile double x = 1;
      while (std::clock() < until)
        for (int i = 0; i < 10000; ++i) x = x * 1.0000001 + 1e-9;
    }
    if (flag("fake.crash")) std::abort();
    if (flag("fake.fail")) {
      std::fprintf(stderr, "fake run failed as asked\n");
      return 1;
    }
    const double a = num("fake.a", 0), b = num("fake.b", 0), seed = num("seed", 0);
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "{\"score\": %.17g, \"abstractions_frozen\": %d, \"samples\": %.17g,\n"
                  " \"skills\": [{\"label\": \"toppled\", \"success_rate\": %.17g, "
                  "\"ok\": true}],\n"
                  " \"note\": \"a, \\\"quoted\\\" text\", \"seed\": %.17g,\n"
                  " \"per_step\": [%s]}\n",
                  10 * a + seed, static_cast<int>(std::lround(a)), 100 * (seed + 1), b, seed,
                  "0,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,21,22,23,24,25,"
                  "26,27,28,29,"
                  "30,31,32,33,34");
    skillab::write_file_atomic(std::filesystem::path(out) / "summary.json", buf);
    std::printf("fake run done\n");
    return 0;
  } catch (const skillab::ConfigError& e) {
    std::fprintf(stderr, "invalid config: %s\n", e.what());
    return 2;
  }
}
