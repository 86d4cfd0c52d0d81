// Tests of the pipeline's World with and without its render thread: the frames, their order and
// the renderer's random stream are the same, a frame is drawn on the render thread while the
// caller steps, and what the renderer throws reaches the caller.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include "skillab/pipeline/skill_options.hpp"
#include "skillab/pipeline/world.hpp"
#include "skillab/rng.hpp"

namespace skillab::pipeline {
namespace {

// A hand on a 5 x 3 grid; the scene's time is the step count, its background the hand's cell.
class CountingSim final : public Simulator {
 public:
  const KinematicModel& kinematics() const override { throw std::logic_error("not used"); }
  void set_roadmap(const Roadmap&) override {}
  void reset(GridCell start, bool) override {
    cell_ = start;
    steps_ = 0;
  }
  void step(Action a) override {
    GridCell n = neighbour(cell_, a);
    if (n.x >= 0 && n.y >= 0 && n.x < 5 && n.y < 3) cell_ = n;
    ++steps_;
  }
  GridCell hand_cell() const override { return cell_; }
  void scene(SceneView& out) const override {
    out.time = steps_;
    out.background = static_cast<float>(cell_.y * 5 + cell_.x);
  }
  GroundTruth ground_truth() const override {
    GroundTruth g;
    g.hand = cell_;
    return g;
  }

 private:
  GridCell cell_{0, 0};
  int steps_ = 0;
};

// Three pixels: the scene's time, its background, and a draw from the renderer's own seeded
// stream (so a frame depends on how many frames came before it). Records the threads it ran on;
// throws on a scene at time `fail_at`. Sleeps a little, so a frame is still in flight when the
// caller steps.
class RecordingRenderer final : public Renderer {
 public:
  explicit RecordingRenderer(int fail_at = -1) : fail_at_(fail_at) {}
  ImageSpec spec() const override { return {3, 1, 1}; }
  void render(const SceneView& scene, Eigen::Ref<Eigen::VectorXf> out) override {
    if (static_cast<int>(scene.time) == fail_at_) throw std::runtime_error("cannot draw");
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    out(0) = static_cast<float>(scene.time);
    out(1) = scene.background;
    out(2) = static_cast<float>(rng_.uniform());
    threads.push_back(std::this_thread::get_id());
    drawn.fetch_add(1);
  }
  std::vector<std::thread::id> threads;  ///< read only after World::sync()
  std::atomic<int> drawn{0};

 private:
  Rng rng_{9};
  int fail_at_;
};

struct Trace {
  std::vector<Eigen::VectorXf> frames;
  std::vector<StepRecord> records;
  std::vector<std::thread::id> render_threads;
};

// 3 windows of 7 random-walk steps, with a synchronous observe() between them.
Trace walk(int threads) {
  auto ren = std::make_shared<RecordingRenderer>();
  World w(std::make_shared<CountingSim>(), ren, 5, 3);
  w.set_threads(threads);
  w.reset({2, 1});
  OptionSpec opt;
  opt.name = "random_walk";
  Rng rng(4);
  Trace t;
  for (int k = 0; k < 3; ++k) {
    OptionExecution exec(opt, nullptr, nullptr);
    exec.begin(w);
    std::vector<Eigen::VectorXf> frames(7);
    std::vector<StepRecord> records(7);
    run_option_steps(w, exec, rng, 7, frames.data(), records.data());
    t.frames.insert(t.frames.end(), frames.begin(), frames.end());
    t.records.insert(t.records.end(), records.begin(), records.end());
    t.frames.push_back(w.observe());
  }
  t.render_threads = ren->threads;
  return t;
}

TEST(World, RenderThreadGivesTheSameFrames) {
  const Trace one = walk(1), two = walk(2);
  ASSERT_EQ(one.frames.size(), 24u);
  ASSERT_EQ(two.frames.size(), one.frames.size());
  for (std::size_t i = 0; i < one.frames.size(); ++i)
    EXPECT_EQ(one.frames[i], two.frames[i]) << "frame " << i;
  for (std::size_t i = 0; i < one.records.size(); ++i) {
    EXPECT_EQ(one.records[i].action, two.records[i].action);
    EXPECT_EQ(one.records[i].to, two.records[i].to);
    // The frame after a step shows that step: the scene's time is the step count.
    EXPECT_EQ(two.frames[i + i / 7](0), static_cast<float>(i + 1));
  }
  // Without the thread every frame is drawn on the caller's; with it, all on one other thread.
  const auto me = std::this_thread::get_id();
  for (auto id : one.render_threads) EXPECT_EQ(id, me);
  ASSERT_FALSE(two.render_threads.empty());
  for (auto id : two.render_threads) {
    EXPECT_NE(id, me);
    EXPECT_EQ(id, two.render_threads.front());
  }
}

// observe_into() returns before the frame is drawn: the caller's next step runs while it is.
TEST(World, ObserveIntoReturnsBeforeTheFrameIsDrawn) {
  auto ren = std::make_shared<RecordingRenderer>();
  World w(std::make_shared<CountingSim>(), ren, 5, 3);
  w.set_threads(2);
  w.reset({0, 0});
  Eigen::VectorXf x;
  w.step(Action::East);
  w.observe_into(x);
  const bool drawn_at_return = ren->drawn.load() > 0;
  w.sync();
  EXPECT_FALSE(drawn_at_return);  // the renderer sleeps 200 µs per frame
  ASSERT_EQ(x.size(), 3);
  EXPECT_EQ(x(0), 1.0f);
  EXPECT_EQ(x(1), 1.0f);  // cell (1, 0)
}

// A renderer's exception on the render thread reaches the caller at the next wait, and the world
// goes on drawing afterwards.
TEST(World, RendererErrorsReachTheCaller) {
  for (int threads : {1, 2}) {
    World w(std::make_shared<CountingSim>(), std::make_shared<RecordingRenderer>(2), 5, 3);
    w.set_threads(threads);
    w.reset({0, 0});
    Eigen::VectorXf x;
    w.step(Action::East);
    w.observe_into(x);
    w.step(Action::East);
    EXPECT_THROW(
        {
          w.observe_into(x);
          w.sync();
        },
        std::runtime_error)
        << threads << " thread(s)";
    w.step(Action::East);
    EXPECT_EQ(w.observe()(0), 3.0f);
  }
}

// Two pixels in [0, 1]: the hand's cell index over 14 and the step count over 10^4.
class CellRenderer final : public Renderer {
 public:
  ImageSpec spec() const override { return {2, 1, 1}; }
  void render(const SceneView& scene, Eigen::Ref<Eigen::VectorXf> out) override {
    out(0) = scene.background / 14.0f;
    out(1) = static_cast<float>(scene.time) / 1e4f;
  }
};

double lag1_autocorrelation(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    den += (v[i] - m) * (v[i] - m);
    if (i > 0) num += (v[i] - m) * (v[i - 1] - m);
  }
  return num / den;
}

// A recording for the shuffled_frames option holds exactly the frames of the random walk its
// draws describe (replayed here by hand from the same seed), in 8 bits.
TEST(World, RecordingHoldsTheRandomWalksFrames) {
  World w(std::make_shared<CountingSim>(), std::make_shared<CellRenderer>(), 5, 3);
  Rng rng(11);
  const std::vector<std::uint8_t> rec = record_random_walk(w, 300, rng);
  ASSERT_EQ(rec.size(), 600u);
  Rng replay(11);
  GridCell cell{static_cast<int>(replay.below(5)), static_cast<int>(replay.below(3))};
  for (int f = 0; f < 300; ++f) {
    const GridCell n = neighbour(cell, static_cast<Action>(replay.below(kNumActions)));
    if (n.x >= 0 && n.y >= 0 && n.x < 5 && n.y < 3) cell = n;
    EXPECT_EQ(rec[2 * f], std::lround(255.0 * (cell.y * 5 + cell.x) / 14.0)) << "frame " << f;
    EXPECT_EQ(rec[2 * f + 1], std::lround(255.0 * (f + 1) / 1e4)) << "frame " << f;
  }
}

// Played back, the frames keep their gray levels and lose their order: the cell pixel, strongly
// correlated from step to step in the walk, is uncorrelated from draw to draw, with the same mean.
TEST(World, PlayedFramesKeepTheirLevelsAndLoseTheirOrder) {
  World w(std::make_shared<CountingSim>(), std::make_shared<CellRenderer>(), 5, 3);
  Rng rng(12);
  const std::vector<std::uint8_t> rec = record_random_walk(w, 4000, rng);
  std::vector<double> walk, played;
  for (std::size_t f = 0; f < 4000; ++f) walk.push_back(rec[2 * f] / 255.0);
  Eigen::VectorXf x;
  for (int i = 0; i < 4000; ++i) {
    play_recorded_frame(rec, 2, rng, x);
    ASSERT_EQ(x.size(), 2);
    played.push_back(x(0));
  }
  EXPECT_GT(lag1_autocorrelation(walk), 0.5);
  EXPECT_LT(std::abs(lag1_autocorrelation(played)), 0.05);
  double mw = 0.0, mp = 0.0;
  for (std::size_t i = 0; i < walk.size(); ++i) {
    mw += walk[i] / 4000.0;
    mp += played[i] / 4000.0;
  }
  EXPECT_NEAR(mp, mw, 0.02);
}

}  // namespace
}  // namespace skillab::pipeline
