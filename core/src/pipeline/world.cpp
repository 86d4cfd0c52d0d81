// The world wrapper and the exploratory options' policies.
#include "skillab/pipeline/world.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

#include "skillab/check.hpp"
#include "skillab/state_io.hpp"

namespace skillab::pipeline {

RenderThread::RenderThread(Renderer& renderer, std::chrono::microseconds spin)
    : renderer_(renderer), spin_(spin) {
  thread_ = std::thread([this] { loop(); });
}

RenderThread::~RenderThread() {
  await_change(kBusy);
  set_state(kStop);
  thread_.join();
}

void RenderThread::set_state(State s) {
  {
    std::lock_guard lock(mutex_);
    state_.store(s, std::memory_order_release);
  }
  changed_.notify_all();
}

RenderThread::State RenderThread::await_change(State from) {
  const auto until = std::chrono::steady_clock::now() + spin_;
  for (int i = 0;; ++i) {
    const int s = state_.load(std::memory_order_acquire);
    if (s != from) return static_cast<State>(s);
    if ((i & 63) == 63 && std::chrono::steady_clock::now() > until) break;
  }
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return state_.load(std::memory_order_relaxed) != from; });
  return static_cast<State>(state_.load(std::memory_order_relaxed));
}

void RenderThread::start(const SceneView* scene, Eigen::VectorXf* out) {
  SKILLAB_CHECK(state_.load(std::memory_order_acquire) == kIdle,
                "RenderThread::start() while a frame is in flight");
  scene_ = scene;
  out_ = out;
  set_state(kBusy);
}

void RenderThread::wait() {
  await_change(kBusy);
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void RenderThread::loop() {
  for (;;) {
    if (await_change(kIdle) == kStop) return;
    try {
      renderer_.render(*scene_, *out_);
    } catch (...) {
      error_ = std::current_exception();
    }
    set_state(kIdle);
  }
}

World::World(std::shared_ptr<Simulator> sim, std::shared_ptr<Renderer> renderer, int cols, int rows)
    : sim_(std::move(sim)), renderer_(std::move(renderer)), cols_(cols), rows_(rows) {
  spec_ = renderer_->spec();
  x_.setZero(spec_.size());
}

World::~World() {
  if (!render_thread_) return;
  try {
    render_thread_->wait();
  } catch (...) {
    // A frame nobody waited for failed; the world is going away.
  }
}

void World::set_threads(int threads, bool probe) {
  SKILLAB_CHECK(threads >= 1, "World::set_threads() needs at least one thread");
  probe_left_ = threads >= 2 && probe && !render_thread_ ? kProbeFrames + kProbeWarmUp : 0;
  probe_seconds_ = 0.0;
  if (threads >= 2 && !probe && !render_thread_)
    render_thread_ = std::make_unique<RenderThread>(*renderer_);
  if (threads < 2 && render_thread_) {
    render_thread_->wait();
    render_thread_.reset();
  }
}

void World::step(Action a) {
  // The physics may run while a frame is drawn: the render thread reads only the scene buffer.
  if (a == Action::HandClose && !hand_.closed) hand_ = {true, sim_->hand_cell(), false};
  if (a == Action::HandOpen) hand_ = {false, {-1, -1}, false};
  const GridCell before = sim_->hand_cell();
  sim_->step(a);
  if (hand_.closed && !(sim_->hand_cell() == before)) hand_.moved = true;
}

const Eigen::VectorXf& World::observe() {
  observe_into(x_);
  sync();
  return x_;
}

void World::observe_into(Eigen::VectorXf& out) {
  if (out.size() != spec_.size()) out.resize(spec_.size());
  if (!render_thread_) {
    sim_->scene(scene_);
    if (probe_left_ == 0) {
      renderer_->render(scene_, out);
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    renderer_->render(scene_, out);
    // The first frames are not timed: they pay for first-use set-up (memory, shader compilation).
    if (probe_left_ <= kProbeFrames)
      probe_seconds_ +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (--probe_left_ == 0) {
      const bool worth = probe_seconds_ >= kWorthFrame * kProbeFrames;
      spdlog::debug("threads: auto: {} frames (after the first {}) took {:.0f} µs each: {}",
                    kProbeFrames, kProbeWarmUp, 1e6 * probe_seconds_ / kProbeFrames,
                    worth ? "frames are drawn on a render thread" : "one thread");
      if (worth) render_thread_ = std::make_unique<RenderThread>(*renderer_);
    }
    return;
  }
  // The scene buffer is free once the frame in flight is drawn.
  render_thread_->wait();
  sim_->scene(scene_);
  render_thread_->start(&scene_, &out);
}

World::Saved World::save_state(std::ostream& out) {
  sync();
  write_header(out, "world-state", 1);
  const GridCell c = cell();
  write_u64(out, static_cast<std::uint64_t>(c.x));
  write_u64(out, static_cast<std::uint64_t>(c.y));
  write_u64(out, hand_.closed ? 1 : 0);
  write_u64(out, static_cast<std::uint64_t>(static_cast<std::int64_t>(hand_.closed_at.x)));
  write_u64(out, static_cast<std::uint64_t>(static_cast<std::int64_t>(hand_.closed_at.y)));
  write_u64(out, hand_.moved ? 1 : 0);
  std::vector<double> x(x_.data(), x_.data() + x_.size());
  write_u64(out, x.size());
  write_doubles(out, x.data(), x.size());
  // Each part is written into a string of its own, so a part that cannot be saved leaves a gap
  // the reader knows about.
  Saved saved;
  std::ostringstream ss, rs;
  saved.simulator = sim_->save_state(ss);
  saved.renderer = renderer_->save_state(rs);
  write_u64(out, saved.simulator ? 1 : 0);
  write_string(out, saved.simulator ? ss.str() : std::string());
  write_u64(out, saved.renderer ? 1 : 0);
  write_string(out, saved.renderer ? rs.str() : std::string());
  return saved;
}

World::Saved World::load_state(std::istream& in) {
  sync();
  read_header(in, "world-state", 1);
  const auto cx = static_cast<std::int64_t>(read_u64(in));
  const auto cy = static_cast<std::int64_t>(read_u64(in));
  const std::uint64_t closed = read_u64(in);
  const auto ax = static_cast<std::int64_t>(read_u64(in));
  const auto ay = static_cast<std::int64_t>(read_u64(in));
  const std::uint64_t moved = read_u64(in);
  const GridCell c{static_cast<int>(cx), static_cast<int>(cy)};
  if (cx < 0 || cy < 0 || cx >= cols_ || cy >= rows_ || closed > 1 || moved > 1 || ax < -1 ||
      ay < -1 || ax >= cols_ || ay >= rows_)
    throw std::runtime_error("world state: corrupt hand cell or command");
  const std::uint64_t n = read_u64(in);
  if (n != 0 && n != static_cast<std::uint64_t>(spec_.size()))
    throw std::runtime_error("world state: a frame of " + std::to_string(n) + " values, expected " +
                             std::to_string(spec_.size()));
  std::vector<double> x(n);
  read_doubles(in, x.data(), x.size());
  Saved saved;
  saved.simulator = read_u64(in) == 1;
  const std::string ss = read_string(in, remaining_bytes(in));
  saved.renderer = read_u64(in) == 1;
  const std::string rs = read_string(in, remaining_bytes(in));
  if (saved.simulator) {
    std::istringstream s(ss);
    sim_->load_state(s);
  } else {
    sim_->reset(c, closed == 1);
  }
  if (saved.renderer) {
    std::istringstream s(rs);
    renderer_->load_state(s);
  }
  hand_ = HandCommand{closed == 1, {static_cast<int>(ax), static_cast<int>(ay)}, moved == 1};
  x_.resize(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) x_[static_cast<Eigen::Index>(i)] = static_cast<float>(x[i]);
  return saved;
}

void World::sync() {
  if (render_thread_) render_thread_->wait();
}

void use_threads(World& world, int setting) {
  world.set_threads(setting > 0 ? setting : default_threads(), setting == 0);
}

std::vector<char> option_cells(const OptionSpec& option, int cols, int rows) {
  std::vector<char> m(static_cast<std::size_t>(cols * rows), 0);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      m[static_cast<std::size_t>(y * cols + x)] = option.in_region({x, y});
  return m;
}

Action option_action(const OptionSpec& option, GridCell cell, int cols, int rows, Rng& rng,
                     const HandCommand* hand) {
  Action allowed[kNumActions];
  int n = 0;
  const bool confined = option.kind == OptionKind::BiasedExplore && option.in_region(cell);
  const bool carry = confined && option.carry && hand && hand->closed;
  const bool held_from_center = carry && hand->closed_at == option.center;
  for (int a = 0; a < kNumActions; ++a) {
    const Action act = static_cast<Action>(a);
    GridCell to = neighbour(cell, act);
    if (to.x < 0 || to.y < 0 || to.x >= cols || to.y >= rows) to = cell;
    if (confined && !option.in_region(to)) continue;
    const bool move = a < static_cast<int>(Action::HandClose);
    if (carry && !held_from_center && move) continue;  // closed elsewhere: hold still
    if (held_from_center && act == Action::HandOpen && !(cell == option.center)) continue;
    allowed[n++] = act;
  }
  if (option.action_weights.empty()) return allowed[rng.below(static_cast<std::uint64_t>(n))];
  double total = 0.0;
  for (int i = 0; i < n; ++i) total += option.action_weights[static_cast<std::size_t>(allowed[i])];
  if (!(total > 0.0)) return allowed[rng.below(static_cast<std::uint64_t>(n))];
  double u = rng.uniform() * total;
  for (int i = 0; i < n; ++i) {
    u -= option.action_weights[static_cast<std::size_t>(allowed[i])];
    if (u < 0.0) return allowed[i];
  }
  return allowed[n - 1];
}

std::vector<Action> path_between(GridCell from, GridCell to) {
  std::vector<Action> p;
  for (int x = from.x; x < to.x; ++x) p.push_back(Action::East);
  for (int x = from.x; x > to.x; --x) p.push_back(Action::West);
  for (int y = from.y; y < to.y; ++y) p.push_back(Action::North);
  for (int y = from.y; y > to.y; --y) p.push_back(Action::South);
  return p;
}

// Where an execution of `option` must start: a biased option's region, a chunk option's skill's
// initiation cells; empty: anywhere.
static std::vector<char> start_region(const OptionSpec& option, int cols, int rows) {
  if (option.kind == OptionKind::BiasedExplore) return option_cells(option, cols, rows);
  if (option.chunk && option.start_cells.size() == static_cast<std::size_t>(cols * rows))
    return option.start_cells;
  return {};
}

GridCell option_start(const OptionSpec& option, GridCell cell, int cols, int rows, Rng& rng) {
  const std::vector<char> m = start_region(option, cols, rows);
  if (m.empty() || m[static_cast<std::size_t>(cell.y * cols + cell.x)]) return cell;
  std::vector<int> idx;
  for (std::size_t i = 0; i < m.size(); ++i)
    if (m[i]) idx.push_back(static_cast<int>(i));
  if (idx.empty())
    throw std::invalid_argument("option '" + option.name +
                                "' has no cell of its region on the grid");
  const int k = idx[rng.below(idx.size())];
  return {k % cols, k / cols};
}

std::vector<Action> approach_actions(const OptionSpec& option, GridCell cell, int cols, int rows,
                                     Rng& rng) {
  const std::vector<char> m = start_region(option, cols, rows);
  if (m.empty() || m[static_cast<std::size_t>(cell.y * cols + cell.x)]) return {};
  std::vector<Action> p;
  if (option.approach_hand_open) p.push_back(Action::HandOpen);
  for (Action a : path_between(cell, option_start(option, cell, cols, rows, rng))) p.push_back(a);
  return p;
}

int approach(World& world, const OptionSpec& option, Rng& rng) {
  const std::vector<Action> p =
      approach_actions(option, world.cell(), world.cols(), world.rows(), rng);
  for (Action a : p) world.step(a);
  return static_cast<int>(p.size());
}

void fill_noise(Eigen::Ref<Eigen::VectorXf> x, Rng& rng) {
  for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = static_cast<float>(rng.uniform());
}

std::vector<std::uint8_t> record_random_walk(World& world, int frames, Rng& rng) {
  const auto pixels = static_cast<std::size_t>(world.spec().size());
  world.reset({static_cast<int>(rng.below(static_cast<std::uint64_t>(world.cols()))),
               static_cast<int>(rng.below(static_cast<std::uint64_t>(world.rows())))});
  std::vector<std::uint8_t> out(pixels * static_cast<std::size_t>(std::max(frames, 0)));
  for (int f = 0; f < frames; ++f) {
    world.step(static_cast<Action>(rng.below(kNumActions)));
    const Eigen::VectorXf& obs = world.observe();
    std::uint8_t* row = out.data() + pixels * static_cast<std::size_t>(f);
    for (std::size_t i = 0; i < pixels; ++i)
      row[i] = static_cast<std::uint8_t>(
          std::lround(255.0f * std::clamp(obs[static_cast<Eigen::Index>(i)], 0.0f, 1.0f)));
  }
  return out;
}

void play_recorded_frame(const std::vector<std::uint8_t>& recording, Eigen::Index pixels, Rng& rng,
                         Eigen::VectorXf& x) {
  SKILLAB_CHECK(
      pixels > 0 && !recording.empty() && recording.size() % static_cast<std::size_t>(pixels) == 0,
      "play_recorded_frame(): the recording is not whole frames");
  const std::size_t frames = recording.size() / static_cast<std::size_t>(pixels);
  const std::uint8_t* row = recording.data() + static_cast<std::size_t>(pixels) * rng.below(frames);
  if (x.size() != pixels) x.resize(pixels);
  for (Eigen::Index i = 0; i < pixels; ++i) x[i] = static_cast<float>(row[i]) / 255.0f;
}

}  // namespace skillab::pipeline
