// Shows that the nes_trm plugin (loaded as a real .so) grows a roadmap on a synthetic humanoid
// chain whose nodes reach their targets under the constraints, and that its cache is reused only
// when valid.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include "skillab/config.hpp"
#include "skillab/loader.hpp"
#include "skillab/roadmap.hpp"
#include "synthetic_chain.hpp"

namespace {

namespace fs = std::filesystem;
using skillab::ConfigNode;
using skillab::GridCell;
using skillab::Roadmap;
using skillab::RoadmapBuilder;
using skillab::test::SyntheticHumanoid;

constexpr double kPi = 3.14159265358979323846;

// A fresh empty directory under the system temp dir.
fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("skillab_nes_trm_test_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// The plugin, loaded through the PluginLoader, configured by YAML text.
std::shared_ptr<RoadmapBuilder> make_builder(const std::string& yaml = "{}",
                                             std::uint64_t seed = 42) {
  static skillab::PluginLoader loader;
  const ConfigNode section = ConfigNode::parse(yaml, "<test>");
  skillab::PluginArgs args;
  args.config = &section;
  args.section = "roadmap";
  args.seed = seed;
  return loader.create<RoadmapBuilder>("nes_trm", args);
}

// The single cache file in `dir`.
fs::path cache_file(const fs::path& dir) {
  fs::path found;
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    found = e.path();
    ++n;
  }
  EXPECT_EQ(n, 1) << "expected one cache file in " << dir;
  return found;
}

// Captures what the plugin logs through spdlog's default logger while alive.
class LogCapture {
 public:
  LogCapture() : sink_(std::make_shared<spdlog::sinks::ostream_sink_mt>(text_)) {
    spdlog::default_logger()->sinks().push_back(sink_);
  }
  ~LogCapture() {
    auto& sinks = spdlog::default_logger()->sinks();
    sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
  }
  std::string text() const { return text_.str(); }

 private:
  std::ostringstream text_;
  std::shared_ptr<spdlog::sinks::ostream_sink_mt> sink_;
};

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / kPi;
}

// Checks every node against the chain's own forward kinematics and the task, independently of the
// plugin's reported numbers.
void expect_roadmap_meets_task(const Roadmap& map, const SyntheticHumanoid& chain) {
  const auto task = chain.task();
  ASSERT_EQ(map.cols, task.cols);
  ASSERT_EQ(map.rows, task.rows);
  ASSERT_EQ(static_cast<int>(map.nodes.size()), map.size());
  EXPECT_EQ(map.chain_id, chain.chain_id());
  double worst_err = 0.0, worst_tilt = 0.0;
  for (int i = 0; i < map.size(); ++i) {
    const auto& n = map.nodes[static_cast<std::size_t>(i)];
    const GridCell c = map.cell(i);
    EXPECT_EQ(n.cell.x, c.x);
    EXPECT_EQ(n.cell.y, c.y);
    const Eigen::Vector3d target = task.origin + Eigen::Vector3d(c.x * task.dx, c.y * task.dy, 0.0);
    ASSERT_EQ(n.posture.size(), 13);
    const auto f = chain.forward(n.posture);
    const double err = (f.hand_position - target).norm();
    const double tilt = angle_deg(f.palm_normal, -Eigen::Vector3d::UnitZ());
    worst_err = std::max(worst_err, err);
    worst_tilt = std::max(worst_tilt, tilt);
    EXPECT_LT(err, 0.01) << "node (" << c.x << "," << c.y << ")";
    EXPECT_LT(tilt, 10.0) << "node (" << c.x << "," << c.y << ")";
    EXPECT_NEAR(n.task_error, err, 1e-12);
    EXPECT_NEAR(n.palm_tilt_deg, tilt, 1e-6);
    for (int j = 0; j < 13; ++j) {
      EXPECT_GE(n.posture[j], chain.joints()[static_cast<std::size_t>(j)].lower);
      EXPECT_LE(n.posture[j], chain.joints()[static_cast<std::size_t>(j)].upper);
    }
    // The soft constraints: left hand inside its region, head towards the gaze target.
    EXPECT_LT((f.left_hand_position - task.left_hand_center).norm(), task.left_hand_radius + 0.005);
    EXPECT_LT(angle_deg(f.gaze_direction, task.gaze_target - f.head_position), 5.0);
  }
  std::printf("roadmap %d x %d: worst task error %.4f mm, worst palm tilt %.4f deg\n", map.cols,
              map.rows, worst_err * 1e3, worst_tilt);
}

// All 50 nodes of the 10 x 5 grid reach their targets (1 cm, 10 deg, limits) with xNES alone (the
// default); a second build loads the same roadmap from the cache.
TEST(NesTrm, GrowsTheFullGridAndReloadsItFromTheCache) {
  const SyntheticHumanoid chain;
  const fs::path dir = temp_dir("full");
  auto builder = make_builder();
  const Roadmap first = builder->build(chain, dir);
  EXPECT_FALSE(first.from_cache);
  expect_roadmap_meets_task(first, chain);
  const fs::path file = cache_file(dir);

  // A second call, and a fresh instance of the plugin, load the cache.
  for (const auto& b : {builder, make_builder()}) {
    const Roadmap again = b->build(chain, dir);
    EXPECT_TRUE(again.from_cache);
    ASSERT_EQ(again.nodes.size(), first.nodes.size());
    for (std::size_t i = 0; i < first.nodes.size(); ++i) {
      EXPECT_EQ(again.nodes[i].posture, first.nodes[i].posture);
      EXPECT_EQ(again.nodes[i].cost, first.nodes[i].cost);
    }
  }
  // Another seed is another cache entry.
  const Roadmap other_seed = make_builder("{}", 43)->build(chain, dir);
  EXPECT_FALSE(other_seed.from_cache);
  fs::remove_all(dir);
}

// With the optional damped least-squares refinement after xNES, the nodes still meet the
// tolerances.
TEST(NesTrm, MeetsTheTolerancesWithTheRefinementToo) {
  const SyntheticHumanoid chain("synthetic-humanoid-v1", {}, 4, 3);
  const Roadmap map = make_builder("{refine_steps: 10}")->build(chain, {});
  EXPECT_FALSE(map.from_cache);
  expect_roadmap_meets_task(map, chain);
}

// A corrupted cache file (one flipped byte, or a truncated file) is rebuilt with a warning, and the
// rebuilt roadmap equals the original (growth is deterministic for a seed).
TEST(NesTrm, RebuildsACorruptedCacheWithAWarning) {
  const SyntheticHumanoid chain("synthetic-humanoid-v1", {}, 3, 2);
  const fs::path dir = temp_dir("corrupt");
  const Roadmap first = make_builder()->build(chain, dir);
  const fs::path file = cache_file(dir);
  const auto size = fs::file_size(file);

  for (int variant = 0; variant < 2; ++variant) {
    if (variant == 0) {
      std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(static_cast<std::streamoff>(size / 2));
      char c = 0;
      f.read(&c, 1);
      f.seekp(static_cast<std::streamoff>(size / 2));
      c = static_cast<char>(c ^ 0x10);
      f.write(&c, 1);
    } else {
      fs::resize_file(file, size - 40);
    }
    LogCapture log;
    const Roadmap rebuilt = make_builder()->build(chain, dir);
    EXPECT_FALSE(rebuilt.from_cache);
    EXPECT_NE(log.text().find("[warning]"), std::string::npos) << log.text();
    EXPECT_NE(log.text().find("rebuilding"), std::string::npos) << log.text();
    ASSERT_EQ(rebuilt.nodes.size(), first.nodes.size());
    for (std::size_t i = 0; i < first.nodes.size(); ++i)
      EXPECT_EQ(rebuilt.nodes[i].posture, first.nodes[i].posture);
    // The rebuilt cache was written whole and is used next time.
    EXPECT_EQ(fs::file_size(file), size);
    EXPECT_TRUE(make_builder()->build(chain, dir).from_cache);
  }
  fs::remove_all(dir);
}

// A cache file made for another kinematic chain is not used, even when it sits under this chain's
// key.
TEST(NesTrm, DoesNotUseACacheMadeForAnotherChain) {
  const SyntheticHumanoid a("chain-a", {}, 3, 2);
  const SyntheticHumanoid b("chain-b", {}, 3, 2);
  const fs::path dir_a = temp_dir("chain_a"), dir_b = temp_dir("chain_b");
  const Roadmap ra = make_builder()->build(a, dir_a);
  EXPECT_EQ(ra.chain_id, "chain-a");
  const fs::path file_a = cache_file(dir_a);
  // Chain b does not pick up a's entry in the same directory.
  const Roadmap rb_same_dir = make_builder()->build(b, dir_a);
  EXPECT_FALSE(rb_same_dir.from_cache);
  EXPECT_EQ(rb_same_dir.chain_id, "chain-b");
  // Chain a's file copied over chain b's cache file is detected and rebuilt with a warning.
  make_builder()->build(b, dir_b);
  const fs::path file_b = cache_file(dir_b);
  fs::copy_file(file_a, file_b, fs::copy_options::overwrite_existing);
  LogCapture log;
  const Roadmap rb = make_builder()->build(b, dir_b);
  EXPECT_FALSE(rb.from_cache);
  EXPECT_EQ(rb.chain_id, "chain-b");
  EXPECT_NE(log.text().find("made for chain 'chain-a'"), std::string::npos) << log.text();
  EXPECT_TRUE(make_builder()->build(b, dir_b).from_cache);
  fs::remove_all(dir_a);
  fs::remove_all(dir_b);
}

// A chain whose link length changed but whose id did not: the loaded postures would not reproduce
// the stored errors, so the cache is rebuilt with a warning.
TEST(NesTrm, RebuildsWhenTheChainChangedUnderTheSameId) {
  SyntheticHumanoid::Geometry longer;
  longer.forearm = 0.29;
  const SyntheticHumanoid a("same-id", {}, 3, 2), changed("same-id", longer, 3, 2);
  const fs::path dir = temp_dir("same_id");
  make_builder()->build(a, dir);
  LogCapture log;
  const Roadmap r = make_builder()->build(changed, dir);
  EXPECT_FALSE(r.from_cache);
  EXPECT_NE(log.text().find("stale"), std::string::npos) << log.text();
  fs::remove_all(dir);
}

// A chain whose task targets lie 2 m away: the nodes are reported in a warning, and with `strict`
// the build fails; a chain with no joints cannot be grown at all.
TEST(NesTrm, ReportsUnreachableTargetsAndRejectsAChainWithoutJoints) {
  // The synthetic chain with its grid moved out of reach.
  class OutOfReach final : public skillab::KinematicModel {
   public:
    explicit OutOfReach(const SyntheticHumanoid& base) : base_(base) {}
    std::string chain_id() const override { return "out-of-reach"; }
    const std::vector<skillab::JointInfo>& joints() const override { return base_.joints(); }
    Eigen::VectorXd home_posture() const override { return base_.home_posture(); }
    skillab::PostureFeatures forward(const Eigen::VectorXd& q) const override {
      return base_.forward(q);
    }
    skillab::RoadmapTask task() const override {
      auto t = base_.task();
      t.origin.x() += 2.0;
      return t;
    }

   private:
    const SyntheticHumanoid& base_;
  };
  const SyntheticHumanoid base("synthetic-humanoid-v1", {}, 2, 1);
  const OutOfReach far(base);
  const std::string quick =
      "{seed_generations: 100, node_generations: 100, seed_restarts: 0, retries: 0";
  {
    LogCapture log;
    const Roadmap map = make_builder(quick + "}")->build(far, {});
    EXPECT_GT(map.nodes[0].task_error, 0.5);
    EXPECT_NE(log.text().find("2 of 2 nodes"), std::string::npos) << log.text();
    EXPECT_NE(log.text().find("outside tolerance"), std::string::npos) << log.text();
  }
  EXPECT_THROW(make_builder(quick + ", strict: true}")->build(far, {}), std::runtime_error);

  class NoJoints final : public skillab::KinematicModel {
   public:
    std::string chain_id() const override { return "no-joints"; }
    const std::vector<skillab::JointInfo>& joints() const override { return joints_; }
    Eigen::VectorXd home_posture() const override { return {}; }
    skillab::PostureFeatures forward(const Eigen::VectorXd&) const override { return {}; }
    skillab::RoadmapTask task() const override { return {}; }

   private:
    std::vector<skillab::JointInfo> joints_;
  };
  EXPECT_THROW(make_builder()->build(NoJoints{}, {}), std::runtime_error);
}

// Unknown keys and out-of-range values in the section are configuration errors.
TEST(NesTrm, RejectsABadConfig) {
  EXPECT_THROW(make_builder("{task_wieght: 3}"), skillab::ConfigError);
  EXPECT_THROW(make_builder("{node_sigma: -1}"), skillab::ConfigError);
  EXPECT_THROW(make_builder("{optimizer: cmaes}"), skillab::ConfigError);
}

}  // namespace
