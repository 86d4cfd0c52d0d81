// The simulator contract, run on one simulator plugin with the roadmap and renderer plugins it
// works with: its group file, unknown keys, the lifecycle errors, reset/step/ground truth
// consistency, scenes the renderer can draw, and determinism by seed.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "conformance.hpp"
#include "skillab/renderer.hpp"
#include "skillab/rng.hpp"
#include "skillab/roadmap.hpp"
#include "skillab/simulator.hpp"
#include "support.hpp"

namespace skillab::conformance {
namespace {

std::shared_ptr<Simulator> make_simulator(const Subject& s, std::uint64_t seed) {
  return make<Simulator>(s.name, section_for(s), seed, "simulator");
}

/// The roadmap of `sim`'s chain, grown by the partner roadmap plugin from its group file (once per
/// test program, in a temporary cache directory).
const Roadmap& roadmap_for(const Subject& s, const Simulator& sim) {
  static std::unique_ptr<Roadmap> built;
  if (!built) {
    const ConfigNode section = group_section(group_file_of("roadmap", s.roadmap), s.roadmap);
    auto builder = make<RoadmapBuilder>(s.roadmap, section, 1, "roadmap");
    test::TempDir cache("skillab-conformance-roadmap");
    built = std::make_unique<Roadmap>(builder->build(sim.kinematics(), cache.path));
  }
  return *built;
}

/// A simulator of seed `seed` with its roadmap installed.
std::shared_ptr<Simulator> ready_simulator(const Subject& s, std::uint64_t seed) {
  auto sim = make_simulator(s, seed);
  sim->set_roadmap(roadmap_for(s, *sim));
  return sim;
}

/// `n` actions drawn uniformly from the six (a fixed sequence for a given `seed`).
std::vector<Action> random_actions(int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Action> out;
  for (int i = 0; i < n; ++i) out.push_back(static_cast<Action>(rng.below(kNumActions)));
  return out;
}

/// Bitwise equality of two ground truths; describes the first difference.
::testing::AssertionResult same_truth(const GroundTruth& a, const GroundTruth& b) {
  if (!(a.hand == b.hand)) return ::testing::AssertionFailure() << "hand cell differs";
  if (a.cup_toppled != b.cup_toppled) return ::testing::AssertionFailure() << "cup_toppled";
  if (a.cup_grasped != b.cup_grasped) return ::testing::AssertionFailure() << "cup_grasped";
  if (a.hand_closed != b.hand_closed) return ::testing::AssertionFailure() << "hand_closed";
  if (a.interactor_active != b.interactor_active)
    return ::testing::AssertionFailure() << "interactor_active";
  if (a.cup_position != b.cup_position)
    return ::testing::AssertionFailure()
           << "cup_position " << a.cup_position.transpose() << " vs " << b.cup_position.transpose();
  if (a.cup_tilt_deg != b.cup_tilt_deg)
    return ::testing::AssertionFailure()
           << "cup_tilt_deg " << a.cup_tilt_deg << " vs " << b.cup_tilt_deg;
  return ::testing::AssertionSuccess();
}

/// Bitwise equality of two scenes' primitives and cameras.
::testing::AssertionResult same_scene(const SceneView& a, const SceneView& b) {
  if (a.primitives.size() != b.primitives.size() || a.cameras.size() != b.cameras.size())
    return ::testing::AssertionFailure() << "different numbers of primitives or cameras";
  for (std::size_t i = 0; i < a.primitives.size(); ++i) {
    const Primitive &p = a.primitives[i], &q = b.primitives[i];
    if (p.name != q.name || p.position != q.position || p.size != q.size ||
        p.orientation.coeffs() != q.orientation.coeffs() || p.shade != q.shade)
      return ::testing::AssertionFailure() << "primitive " << i << " (" << p.name << ") differs";
  }
  for (std::size_t i = 0; i < a.cameras.size(); ++i)
    if (a.cameras[i].position != b.cameras[i].position ||
        a.cameras[i].target != b.cameras[i].target)
      return ::testing::AssertionFailure() << "camera " << i << " differs";
  if (a.time != b.time) return ::testing::AssertionFailure() << "time differs";
  return ::testing::AssertionSuccess();
}

class SimulatorConformance : public ::testing::TestWithParam<Subject> {};

// The shipped group file names this plugin and creates it, and each of its keys is accepted alone.
TEST_P(SimulatorConformance, GroupFileCreatesThePlugin) {
  expect_group_file_valid<Simulator>(GetParam(), "simulator");
}

// An unknown or misspelt key is a ConfigError whose message names the key.
TEST_P(SimulatorConformance, UnknownKeyIsAConfigErrorNamingIt) {
  expect_unknown_keys_rejected<Simulator>(GetParam(), "simulator");
}

// reset() before set_roadmap() and step() before reset() are std::logic_error; a roadmap of
// another chain or with no nodes is std::invalid_argument; a start off the grid is
// std::out_of_range.
TEST_P(SimulatorConformance, LifecycleErrors) {
  auto sim = make_simulator(GetParam(), 1);
  EXPECT_THROW(sim->reset({0, 0}), std::logic_error);
  const Roadmap& good = roadmap_for(GetParam(), *sim);
  Roadmap other = good;
  other.chain_id += " (another chain)";
  EXPECT_THROW(sim->set_roadmap(other), std::invalid_argument);
  Roadmap empty = good;
  empty.nodes.clear();
  EXPECT_THROW(sim->set_roadmap(empty), std::invalid_argument);
  sim->set_roadmap(good);
  EXPECT_THROW(sim->step(Action::East), std::logic_error);
  EXPECT_THROW(sim->reset({good.cols, 0}), std::out_of_range);
  EXPECT_THROW(sim->reset({0, -1}), std::out_of_range);
  EXPECT_NO_THROW(sim->reset({good.cols - 1, good.rows - 1}));
  EXPECT_NO_THROW(sim->step(Action::North));
}

// After reset() the hand is at the start with the chosen hand state; every move goes to the
// neighbouring cell (or stays put at the grid's edge), the hand state is what was last commanded,
// and the ground truth agrees with hand_cell(), over 200 random actions.
TEST_P(SimulatorConformance, ResetStepAndGroundTruthAgree) {
  auto sim = ready_simulator(GetParam(), 1);
  const Roadmap& map = roadmap_for(GetParam(), *sim);
  for (const bool closed : {false, true}) {
    const GridCell start{map.cols / 2, map.rows / 2};
    sim->reset(start, closed);
    EXPECT_EQ(sim->hand_cell(), start);
    EXPECT_EQ(sim->ground_truth().hand, start);
    EXPECT_EQ(sim->ground_truth().hand_closed, closed);
  }
  sim->reset({0, 0});
  EXPECT_FALSE(sim->ground_truth().hand_closed);
  GridCell want{0, 0};
  bool closed = false;
  int step = 0;
  for (const Action a : random_actions(200, 17)) {
    SCOPED_TRACE("step " + std::to_string(step++) + " " + std::string(action_name(a)));
    const GridCell next = neighbour(want, a);
    if (map.contains(next)) want = next;
    if (a == Action::HandClose) closed = true;
    if (a == Action::HandOpen) closed = false;
    sim->step(a);
    ASSERT_EQ(sim->hand_cell(), want);
    ASSERT_TRUE(map.contains(sim->hand_cell()));
    const GroundTruth gt = sim->ground_truth();
    ASSERT_EQ(gt.hand, want);
    ASSERT_EQ(gt.hand_closed, closed);
    ASSERT_TRUE(gt.cup_position.allFinite());
    ASSERT_TRUE(std::isfinite(gt.cup_tilt_deg));
    ASSERT_FALSE(gt.cup_grasped && !gt.hand_closed) << "the cup is held by an open hand";
  }
}

// The scene has exactly the cameras the renderer expects (any old content of the SceneView is
// replaced), and the renderer draws it into values in [0, 1].
TEST_P(SimulatorConformance, SceneHasTheRenderersCameras) {
  auto sim = ready_simulator(GetParam(), 1);
  const Subject& s = GetParam();
  const ConfigNode rsec = group_section(group_file_of("renderer", s.renderer), s.renderer);
  auto renderer = make<Renderer>(s.renderer, rsec, 1, "renderer");
  sim->reset({0, 0});
  SceneView v;
  Primitive junk;
  junk.name = "left_over_from_before";
  v.primitives.push_back(junk);
  v.cameras.resize(7);
  Eigen::VectorXf image(renderer->spec().size());
  for (const Action a : random_actions(20, 5)) {
    sim->step(a);
    sim->scene(v);
    ASSERT_EQ(static_cast<int>(v.cameras.size()), renderer->spec().cameras);
    ASSERT_FALSE(v.primitives.empty());
    for (const Primitive& p : v.primitives) ASSERT_NE(p.name, junk.name);
    renderer->render(v, image);
    ASSERT_GE(image.minCoeff(), 0.0f);
    ASSERT_LE(image.maxCoeff(), 1.0f);
  }
}

// Two instances with the same seed given the same actions have bitwise identical ground truth and
// scenes at every step.
TEST_P(SimulatorConformance, SameSeedAndActionsSameGroundTruth) {
  auto a = ready_simulator(GetParam(), 21), b = ready_simulator(GetParam(), 21);
  a->reset({1, 1});
  b->reset({1, 1});
  ASSERT_TRUE(same_truth(a->ground_truth(), b->ground_truth()));
  SceneView va, vb;
  int step = 0;
  for (const Action act : random_actions(200, 23)) {
    a->step(act);
    b->step(act);
    ASSERT_TRUE(same_truth(a->ground_truth(), b->ground_truth())) << "step " << step;
    a->scene(va);
    b->scene(vb);
    ASSERT_TRUE(same_scene(va, vb)) << "step " << step;
    ++step;
  }
}

// A different seed changes the ground truth of a simulator that draws from its seed, for the same
// actions (run only for those).
TEST_P(SimulatorConformance, DifferentSeedDiffersWhenSeeded) {
  if (!GetParam().seeded) GTEST_SKIP() << GetParam().name << " is deterministic";
  auto a = ready_simulator(GetParam(), 21), b = ready_simulator(GetParam(), 22);
  a->reset({1, 1});
  b->reset({1, 1});
  bool differed = !same_truth(a->ground_truth(), b->ground_truth());
  for (const Action act : random_actions(400, 23)) {
    if (differed) break;
    a->step(act);
    b->step(act);
    differed = !same_truth(a->ground_truth(), b->ground_truth());
  }
  EXPECT_TRUE(differed) << "seeds 21 and 22 gave the same ground truth for 400 steps";
}

INSTANTIATE_TEST_SUITE_P(SKILLAB_CONFORMANCE_ID, SimulatorConformance,
                         ::testing::Values(subject()));

}  // namespace
}  // namespace skillab::conformance
