// The robot's world as the pipeline uses it (a simulator, a renderer and the roadmap they share),
// and the exploratory options' policies that act on it.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <istream>
#include <memory>
#include <mutex>
#include <ostream>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "skillab/pipeline/pipeline_export.hpp"
#include "skillab/pipeline/settings.hpp"
#include "skillab/renderer.hpp"
#include "skillab/rng.hpp"
#include "skillab/roadmap.hpp"
#include "skillab/scene.hpp"
#include "skillab/simulator.hpp"

namespace skillab::pipeline {

/// What the robot last commanded its hand (its own motor command, not the world's ground truth).
/// A reset sets it: the robot chooses the hand it starts with.
struct HandCommand {
  bool closed = false;
  GridCell closed_at{-1, -1};  ///< the cell where the hand-close was commanded; (-1, -1): unknown
  bool moved = false;          ///< the hand is closed and the arm has moved to another cell since
};

/// Draws frames on a thread of its own, one at a time, so that the caller can step the physics
/// while the last frame is drawn. The renderer is used only on this thread once it exists (an
/// OpenGL context is then current on one thread only). Frames come out exactly as when drawn on the
/// caller's thread: the same renderer draws the same scenes in the same order.
class RenderThread {
 public:
  /// How long a side busy-waits for the other before it sleeps.
  static constexpr std::chrono::microseconds kDefaultSpin{200};
  explicit RenderThread(Renderer& renderer, std::chrono::microseconds spin = kDefaultSpin);
  ~RenderThread();
  RenderThread(const RenderThread&) = delete;
  RenderThread& operator=(const RenderThread&) = delete;
  /// Starts drawing `scene` into `out`; both must stay untouched until wait() returns. Call wait()
  /// first if a frame may be in flight.
  void start(const SceneView* scene, Eigen::VectorXf* out);
  /// Waits for the frame in flight (none: returns at once); rethrows what the renderer threw.
  void wait();

 private:
  enum State : int { kIdle, kBusy, kStop };
  void loop();
  /// Sets the state and wakes whoever sleeps on it. The store happens with mutex_ held, so a waiter
  /// that found the old state under the lock is already asleep on changed_ and gets the wake-up.
  void set_state(State s);
  /// Returns the first state that differs from `from`: busy-waits for up to spin_, then sleeps
  /// on changed_ with the predicate checked under mutex_.
  State await_change(State from);
  Renderer& renderer_;
  const SceneView* scene_ = nullptr;
  Eigen::VectorXf* out_ = nullptr;
  std::exception_ptr error_;
  // The hand-off. A frame is often done (or the next one due) within microseconds and waking a
  // sleeping thread costs tens of them, so each side spins on state_ a little before it sleeps.
  // state_ is written only with mutex_ held (read without it while spinning): a condition
  // variable whose predicate is read and written under its mutex cannot lose a wake-up. The
  // hand-off before this one slept in std::atomic::wait (GCC 12's libstdc++) and once left a run
  // with every thread asleep for good; a stress test did not reproduce that, so the cause is
  // unknown, and this protocol does not depend on it.
  std::atomic<int> state_{kIdle};
  std::mutex mutex_;
  std::condition_variable changed_;
  std::chrono::microseconds spin_;
  std::thread thread_;
};

/// One step of a window: where the hand was and went, the action, and the world's ground truth
/// after it.
struct StepRecord {
  GridCell from, to;
  bool hand_from = false, hand_to = false;    ///< the robot's hand command before and after
  bool moved_from = false, moved_to = false;  ///< moved since the hand closed, before and after
  int action = -1;                            ///< -1: no action (noise)
  GroundTruth gt;
};

/// A simulator and a renderer; observe() renders the current scene into x().
///
/// With a render thread (set_threads(2)), observe_into() draws the frame while the caller goes on
/// to the next physics step; nothing else changes: the frames, the states and every random draw
/// are the same as without it.
class SKILLAB_PIPELINE_EXPORT World {
 public:
  World(std::shared_ptr<Simulator> sim, std::shared_ptr<Renderer> renderer, int cols, int rows);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  /// 1: everything on the caller's thread; 2 or more: frames are drawn on a render thread. With
  /// `probe`, the first kProbeWarmUp + kProbeFrames frames are drawn on the caller's thread, the
  /// last kProbeFrames of them timed, and the
  /// render thread starts only if they took kWorthFrame or more on average (handing a frame to
  /// another thread costs a few microseconds: a world that draws in microseconds runs slower with
  /// it). Either way the frames are the same.
  void set_threads(int threads, bool probe = false);
  static constexpr int kProbeFrames = 50;
  static constexpr int kProbeWarmUp = 20;
  static constexpr double kWorthFrame = 100e-6;  ///< seconds per frame
  int threads() const { return render_thread_ ? 2 : 1; }
  /// Starts over at `start` with the hand open or closed (a closed start holds nothing: the cell
  /// it was closed at is unknown).
  void reset(GridCell start, bool hand_closed = false) {
    sync();
    sim_->reset(start, hand_closed);
    hand_ = HandCommand{hand_closed, {-1, -1}, false};
  }
  void step(Action a);
  const HandCommand& hand() const { return hand_; }
  /// Renders the current scene into x() and returns it.
  const Eigen::VectorXf& observe();
  /// Renders the current scene into `out` (sized here); with a render thread the frame may still be
  /// in flight when this returns: `out` is complete after the next sync(), observe(), reset() or
  /// observe_into(). Does not change x().
  void observe_into(Eigen::VectorXf& out);
  /// Draws the current frame that nobody looks at, so that a renderer's random stream (pixel
  /// noise) stays in step with a run that looks; on the render thread if there is one.
  void observe_unseen() { observe_into(unseen_); }
  /// Waits until every frame started by observe_into() is drawn.
  void sync();
  const Eigen::VectorXf& x() const { return x_; }
  GridCell cell() const { return sim_->hand_cell(); }
  GroundTruth truth() const { return sim_->ground_truth(); }
  int cols() const { return cols_; }
  int rows() const { return rows_; }
  bool contains(GridCell c) const { return c.x >= 0 && c.y >= 0 && c.x < cols_ && c.y < rows_; }
  ImageSpec spec() const { return spec_; }
  Simulator& simulator() { return *sim_; }
  /// Writes the world's state (the simulator's, the renderer's, the hand command, the last frame)
  /// for a checkpoint. Returns which of the simulator's and renderer's states could be saved; what
  /// could not is restarted by load_state (below).
  struct Saved {
    bool simulator = false, renderer = false;
  };
  Saved save_state(std::ostream& out);
  /// Reads what save_state() wrote. A simulator whose state was not saved is reset at the saved
  /// hand cell and command (the cup at home); a renderer's, kept as it is. Throws
  /// std::runtime_error on corrupt input.
  Saved load_state(std::istream& in);

 private:
  std::shared_ptr<Simulator> sim_;
  std::shared_ptr<Renderer> renderer_;
  ImageSpec spec_;
  SceneView scene_;
  Eigen::VectorXf x_, unseen_;
  int cols_, rows_;
  HandCommand hand_;
  std::unique_ptr<RenderThread> render_thread_;
  int probe_left_ = 0;          ///< frames still to time before the render thread may start
  double probe_seconds_ = 0.0;  ///< time of the frames timed so far
};

/// Sets `world`'s threads from the run's `threads` setting (PipelineSettings::threads; 0: auto,
/// which probes the frames' cost before starting a render thread).
void use_threads(World& world, int setting);

/// The cells of `option`'s region (its initiation set over S†) on a cols x rows grid, as a 0/1
/// mask.
std::vector<char> option_cells(const OptionSpec& option, int cols, int rows);

/// The next action of a random-walk or biased-explore option in `cell`, drawn by the option's
/// action weights (uniform without). Biased explore draws only among the actions whose result stays
/// in the region (a move off the grid leaves the pose unchanged, so it stays too); with
/// `hand_rule: carry` and the hand command `hand`, a hand closed outside the centre cell does not
/// move, and a hand closed in the centre cell opens only there.
Action option_action(const OptionSpec& option, GridCell cell, int cols, int rows, Rng& rng,
                     const HandCommand* hand = nullptr);

/// Moves that walk the hand from `from` to `to` (east/west first, then north/south).
std::vector<Action> path_between(GridCell from, GridCell to);

/// Biased explore's start: if `cell` is outside the region, a uniformly drawn region cell to walk
/// to; otherwise `cell` itself.
GridCell option_start(const OptionSpec& option, GridCell cell, int cols, int rows, Rng& rng);

/// The unobserved moves that take a biased option from `cell` into its region before it starts:
/// a Hand-open first when the option's `approach_hand` is open (an open hand passes over the cup in
/// the bullet world, a closed one knocks it over on the way in), then the path to a random region
/// cell. Empty when `cell` is already in the region or the option is not biased.
std::vector<Action> approach_actions(const OptionSpec& option, GridCell cell, int cols, int rows,
                                     Rng& rng);
/// Steps `world` through approach_actions() from its current cell; returns how many steps it took.
int approach(World& world, const OptionSpec& option, Rng& rng);

/// Fills `x` with seeded uniform noise in [0, 1) (the "watching static" stream).
void fill_noise(Eigen::Ref<Eigen::VectorXf> x, Rng& rng);

/// Records `frames` frames of a random walk in `world` (the six actions uniformly, from a random
/// cell with the hand open; every draw from `rng`): frames x world.spec().size() gray levels in 8
/// bits, frame after frame (frame f is what the robot sees after step f + 1).
std::vector<std::uint8_t> record_random_walk(World& world, int frames, Rng& rng);
/// Fills `x` (sized here) with a frame of `recording` (as record_random_walk writes it, `pixels`
/// per frame) drawn uniformly from `rng`, its gray levels back in [0, 1].
void play_recorded_frame(const std::vector<std::uint8_t>& recording, Eigen::Index pixels, Rng& rng,
                         Eigen::VectorXf& x);

}  // namespace skillab::pipeline
