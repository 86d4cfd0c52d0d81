// Shows that the render thread's hand-off loses no wake-up: 10^6 frames handed over and back with
// random delays on both sides (so that either side may be asleep, spinning or busy at the moment
// the other hands over) all arrive, in order, well before a watchdog gives up.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>

#include "skillab/pipeline/world.hpp"
#include "skillab/rng.hpp"

namespace skillab::pipeline {
namespace {

using Clock = std::chrono::steady_clock;

// Busy for `ns` nanoseconds, without sleeping: a sleeping thread would let the other side settle.
void busy_for(double ns) {
  const auto until = Clock::now() + std::chrono::nanoseconds(static_cast<long long>(ns));
  while (Clock::now() < until) {
  }
}

// A random delay in [0, 2 * spin]: about half the hand-overs meet the other side still spinning,
// the others find it asleep or about to sleep (the window where a wake-up can be lost); now and
// then none at all.
double random_delay_ns(Rng& rng, double spin_ns) {
  const double u = rng.uniform();
  if (u < 0.1) return 0.0;
  return 2.0 * spin_ns * rng.uniform();
}

// Writes the scene's time into its one pixel after a random delay drawn from its own stream.
class DelayRenderer final : public Renderer {
 public:
  explicit DelayRenderer(double spin_ns) : spin_ns_(spin_ns) {}
  ImageSpec spec() const override { return {1, 1, 1}; }
  void render(const SceneView& scene, Eigen::Ref<Eigen::VectorXf> out) override {
    busy_for(random_delay_ns(rng_, spin_ns_));
    out(0) = static_cast<float>(scene.time);
  }

 private:
  Rng rng_{17};
  double spin_ns_;
};

// Aborts the test program when the work has not finished in time: a lost wake-up leaves both
// threads asleep for good, and a hung test would say nothing.
class Watchdog {
 public:
  explicit Watchdog(std::chrono::seconds limit)
      : thread_([this, limit] {
          std::unique_lock lock(mutex_);
          if (!done_cv_.wait_for(lock, limit, [this] { return done_; })) {
            std::fprintf(stderr,
                         "render thread stress test: no progress in %lld s (a lost wake-up)\n",
                         static_cast<long long>(limit.count()));
            std::abort();
          }
        }) {}
  ~Watchdog() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_all();
    thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread thread_;
};

struct StressResult {
  long frames = 0;
  long wrong = 0;
  double seconds = 0.0;
};

// Hands `frames` frames to a render thread whose hand-off spins for `spin`, the caller and the
// renderer each waiting a random while per frame.
StressResult stress(long frames, std::chrono::microseconds spin, std::uint64_t seed) {
  // With no spin at all, delays of up to 2 µs.
  const double spin_ns = spin.count() > 0 ? 1000.0 * static_cast<double>(spin.count()) : 1000.0;
  DelayRenderer renderer(spin_ns);
  Rng rng(seed);
  StressResult r;
  const auto t0 = Clock::now();
  {
    RenderThread thread(renderer, spin);
    SceneView scene;
    Eigen::VectorXf out(1);
    for (long i = 0; i < frames; ++i) {
      scene.time = static_cast<double>(i);
      thread.start(&scene, &out);
      busy_for(random_delay_ns(rng, spin_ns));
      thread.wait();
      if (out(0) != static_cast<float>(i)) ++r.wrong;
      ++r.frames;
    }
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

// 10^6 hand-overs under the watchdog, every frame back and in order; prints the rate.
void expect_a_million_hand_overs(std::chrono::microseconds spin, std::uint64_t seed,
                                 const char* what) {
  Watchdog dog(std::chrono::seconds(240));
  const StressResult r = stress(1000000, spin, seed);
  std::printf("%s: %ld hand-overs in %.2f s (%.0f per second)\n", what, r.frames, r.seconds,
              static_cast<double>(r.frames) / r.seconds);
  EXPECT_EQ(r.frames, 1000000);
  EXPECT_EQ(r.wrong, 0);
}

// Every hand-over may end in a sleep (no spinning): the path where a wake-up can be lost.
TEST(RenderThreadStress, AMillionFramesWithoutSpinning) {
  expect_a_million_hand_overs(std::chrono::microseconds(0), 1, "no spin");
}

// A spin of 5 µs and delays of 0-10 µs on both sides: the world's timing (a 200 µs spin, frames
// and physics steps of 300-500 µs) scaled down, so that a million hand-overs take seconds.
TEST(RenderThreadStress, AMillionFramesAroundTheSpin) {
  expect_a_million_hand_overs(std::chrono::microseconds(5), 2, "5 µs spin");
}

// What the renderer throws reaches the caller's wait(), and the thread goes on drawing afterwards.
class ThrowingRenderer final : public Renderer {
 public:
  ImageSpec spec() const override { return {1, 1, 1}; }
  void render(const SceneView& scene, Eigen::Ref<Eigen::VectorXf> out) override {
    if (static_cast<long>(scene.time) % 3 == 1) throw std::runtime_error("cannot draw");
    out(0) = static_cast<float>(scene.time);
  }
};

TEST(RenderThreadStress, ErrorsReachTheCallerEveryTime) {
  ThrowingRenderer renderer;
  RenderThread thread(renderer, std::chrono::microseconds(0));
  SceneView scene;
  Eigen::VectorXf out(1);
  int thrown = 0;
  for (int i = 0; i < 3000; ++i) {
    scene.time = i;
    thread.start(&scene, &out);
    try {
      thread.wait();
      EXPECT_EQ(out(0), static_cast<float>(i));
    } catch (const std::runtime_error&) {
      ++thrown;
      EXPECT_EQ(i % 3, 1);
    }
  }
  EXPECT_EQ(thrown, 1000);
}

}  // namespace
}  // namespace skillab::pipeline
