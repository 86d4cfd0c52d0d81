// `skillab render CONFIG [overrides] [--steps N] [--policy random|FILE] --out DIR`: runs an
// exploration in the config's world (simulator, renderer, roadmap) and writes what the robot sees,
// so that a person can check the world: frames (both eyes side by side), a contact sheet, a video,
// and the ground truth of every frame in labels.csv.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include <Eigen/Core>

#include "command.hpp"
#include "config_args.hpp"
#include "skillab/components.hpp"
#include "skillab/io.hpp"
#include "skillab/renderer.hpp"
#include "skillab/rng.hpp"
#include "skillab/roadmap.hpp"
#include "skillab/run_dir.hpp"
#include "skillab/run_dir_lock.hpp"
#include "skillab/simulator.hpp"

#ifdef SKILLAB_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#endif

namespace fs = std::filesystem;

namespace {

using namespace skillab;

struct RenderArgs {
  cli::ConfigArgs config;
  long steps = -1;  // -1: 500 for the random policy, the file's length for a FILE policy
  std::string policy = "random";
  std::string out;
  std::vector<int> start;
  int scale = 4;
  int every = 1;
  double fps = 10.0;
  int sheet = 40;
  bool no_video = false;
  bool no_progress = false;
  bool overwrite = false;
};

// Takes the lock of `out` (as a run does: no run and no other render writes into it meanwhile) and
// refuses a directory that holds a run, whose config.yaml a render would replace; with
// --overwrite the run's files are removed first, under `skillab run --overwrite`'s rules.
std::unique_ptr<RunDirLock> claim_out_dir(const fs::path& out, bool overwrite) {
  std::unique_ptr<RunDirLock> lock;
  try {
    lock = std::make_unique<RunDirLock>(out, "skillab render");
    std::vector<fs::path> run_files;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out, ec)) {
      const fs::path n = e.path().filename();
      if (n != "config.yaml" && n != kRunLockFile && is_run_output(n))
        run_files.push_back(e.path());
    }
    if (ec) throw std::runtime_error("cannot list " + out.string() + ": " + ec.message());
    std::sort(run_files.begin(), run_files.end());
    if (!run_files.empty() && !overwrite)
      throw RunDirError("output directory " + out.string() + " holds a run (" +
                        names_of(run_files) +
                        "), whose config.yaml a render would replace; nothing was changed. "
                        "Choose another --out or pass --overwrite (which removes the run's "
                        "files first)");
    if (!run_files.empty()) prepare_run_dir(out, true);
  } catch (const RunDirError& e) {
    throw cli::UsageError(e.what());
  }
  return lock;
}

// Action names as in logs ("north", "hand_close"), case-insensitive, '-' or ' ' for '_', and the
// short forms n, e, s, w, close, open.
bool parse_action(std::string word, Action& out) {
  for (char& c : word) {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (c == '-' || c == ' ') c = '_';
  }
  for (int i = 0; i < kNumActions; ++i)
    if (action_name(static_cast<Action>(i)) == word) {
      out = static_cast<Action>(i);
      return true;
    }
  const std::pair<const char*, Action> shorts[] = {{"n", Action::North},
                                                   {"e", Action::East},
                                                   {"s", Action::South},
                                                   {"w", Action::West},
                                                   {"close", Action::HandClose},
                                                   {"open", Action::HandOpen},
                                                   {"handclose", Action::HandClose},
                                                   {"handopen", Action::HandOpen}};
  for (const auto& [name, a] : shorts)
    if (word == name) {
      out = a;
      return true;
    }
  return false;
}

// A policy file: one action name per line; blank lines and lines starting with '#' are skipped.
std::vector<Action> read_policy(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw cli::UsageError("--policy: cannot read " + file.string());
  std::vector<Action> out;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos || line[b] == '#') continue;
    const auto e = line.find_last_not_of(" \t\r");
    const std::string word = line.substr(b, e - b + 1);
    Action a{};
    if (!parse_action(word, a))
      throw cli::UsageError(file.string() + ":" + std::to_string(lineno) + ": '" + word +
                            "' is not an action (north, east, south, west, hand_close, hand_open)");
    out.push_back(a);
  }
  if (out.empty()) throw cli::UsageError("--policy: " + file.string() + " holds no actions");
  return out;
}

std::string csv_row(long frame, const std::string& action, const GroundTruth& g, double time) {
  char buf[256];
  std::snprintf(
      buf, sizeof buf, "%ld,%s,%d,%d,%d,%d,%d,%d,%.6f,%.6f,%.6f,%.3f,%.4f,%d,%.3f,%d,%d\n", frame,
      action.c_str(), g.hand.x, g.hand.y, g.hand_closed ? 1 : 0, g.cup_toppled ? 1 : 0,
      g.cup_grasped ? 1 : 0, g.interactor_active ? 1 : 0, g.cup_position.x(), g.cup_position.y(),
      g.cup_position.z(), g.cup_tilt_deg, time, g.cup_occluded ? 1 : 0, g.cup_occluded_share,
      g.cup_on_tray ? 1 : 0, g.cup_displaced ? 1 : 0);
  return buf;
}

std::string caption(long frame, const std::string& action, const GroundTruth& g) {
  std::string s = "t=" + std::to_string(frame) + " " + action + " (" + std::to_string(g.hand.x) +
                  "," + std::to_string(g.hand.y) + ")";
  if (g.hand_closed) s += " closed";
  if (g.cup_toppled) s += " TOPPLED";
  if (g.cup_grasped) s += " GRASPED";
  if (g.interactor_active) s += " INTERACTOR";
  if (g.cup_occluded) s += " OCCLUDED";
  if (g.cup_on_tray) s += " ON TRAY";
  if (g.cup_displaced) s += " DISPLACED";
  return s;
}

#ifdef SKILLAB_HAVE_OPENCV
// The cameras side by side (left eye first), 8-bit gray, scaled up by `scale` (nearest neighbour).
cv::Mat side_by_side(const Eigen::VectorXf& obs, const ImageSpec& spec, int scale) {
  cv::Mat row(spec.height, spec.width * spec.cameras, CV_8UC1);
  for (int k = 0; k < spec.cameras; ++k)
    for (int y = 0; y < spec.height; ++y)
      for (int x = 0; x < spec.width; ++x) {
        const float v = obs[(k * spec.height + y) * spec.width + x];
        row.at<unsigned char>(y, k * spec.width + x) =
            static_cast<unsigned char>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
      }
  if (scale == 1) return row;
  cv::Mat big;
  cv::resize(row, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
  return big;
}

void put_caption(cv::Mat& bgr, const std::string& text) {
  const double size = std::max(0.35, bgr.rows / 500.0);
  cv::putText(bgr, text, cv::Point(4, bgr.rows - 6), cv::FONT_HERSHEY_SIMPLEX, size,
              cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(bgr, text, cv::Point(4, bgr.rows - 6), cv::FONT_HERSHEY_SIMPLEX, size,
              cv::Scalar(80, 255, 255), 1, cv::LINE_AA);
}

void write_png(const fs::path& path, const cv::Mat& img) {
  if (!cv::imwrite(path.string(), img)) throw std::runtime_error("cannot write " + path.string());
}
#else
void write_pgm(const fs::path& path, const Eigen::VectorXf& obs, const ImageSpec& spec) {
  const int W = spec.width * spec.cameras, H = spec.height;
  std::string data = "P5\n" + std::to_string(W) + " " + std::to_string(H) + "\n255\n";
  for (int y = 0; y < H; ++y)
    for (int k = 0; k < spec.cameras; ++k)
      for (int x = 0; x < spec.width; ++x)
        data.push_back(static_cast<char>(
            std::lround(std::clamp(obs[(k * H + y) * spec.width + x], 0.0f, 1.0f) * 255.0f)));
  write_file_atomic(path, data);
}
#endif

int run_render(const RenderArgs& a) {
  if (a.out.empty()) throw cli::UsageError("--out DIR is required");
  if (a.scale < 1 || a.scale > 16) throw cli::UsageError("--scale must be in 1..16");
  if (a.every < 1) throw cli::UsageError("--every must be at least 1");
  if (!(a.fps > 0)) throw cli::UsageError("--fps must be positive");
  if (!a.start.empty() && a.start.size() != 2)
    throw cli::UsageError("--start takes two numbers: X Y (or X,Y)");

  const ResolvedConfig cfg = a.config.resolve();
  std::vector<Action> script;
  const bool random = a.policy == "random";
  if (!random) script = read_policy(a.policy);
  const long steps = a.steps >= 0 ? a.steps : (random ? 500 : static_cast<long>(script.size()));
  const fs::path out = a.out;
  // Held until the render ends; nothing is written before.
  const std::unique_ptr<RunDirLock> lock = claim_out_dir(out, a.overwrite);

  const std::uint64_t seed = config_seed(cfg.root);
  Components comps(cfg.root, seed, skillab::default_cache_dir());
  auto sim = comps.make<Simulator>("main");
  auto renderer = comps.make<Renderer>("main");
  auto builder = comps.make<RoadmapBuilder>("main");
  const auto t0 = std::chrono::steady_clock::now();
  const Roadmap roadmap = builder->build(sim->kinematics(), comps.cache_dir());
  spdlog::info("roadmap: {} x {} nodes{}", roadmap.cols, roadmap.rows,
               roadmap.from_cache ? " (from the cache)" : "");
  sim->set_roadmap(roadmap);
  GridCell start{roadmap.cols / 2, roadmap.rows / 2};
  if (a.start.size() == 2) start = {a.start[0], a.start[1]};
  if (!roadmap.contains(start))
    throw cli::UsageError("--start: cell (" + std::to_string(start.x) + ", " +
                          std::to_string(start.y) + ") is off the " + std::to_string(roadmap.cols) +
                          " x " + std::to_string(roadmap.rows) + " grid");
  sim->reset(start);
  const ImageSpec spec = renderer->spec();

  fs::create_directories(out / "frames");
  write_file_atomic(out / "config.yaml", cfg.root.to_yaml());

  Rng policy_rng(derive_seed(seed, "render/policy"));
  Eigen::VectorXf obs(spec.size());
  SceneView scene;
  std::string csv =
      "frame,action,hand_x,hand_y,hand_closed,cup_toppled,cup_grasped,interactor_active,cup_x,"
      "cup_y,cup_z,cup_tilt_deg,time_s,cup_occluded,cup_occluded_share,cup_on_tray,cup_displaced\n";

#ifdef SKILLAB_HAVE_OPENCV
  cv::VideoWriter video;
  const int tiles = std::max(0, std::min<int>(a.sheet, static_cast<int>(steps) + 1));
  std::vector<long> sheet_frames;
  for (int i = 0; i < tiles; ++i)
    sheet_frames.push_back(tiles == 1 ? 0 : std::lround(double(i) * steps / (tiles - 1)));
  std::vector<cv::Mat> sheet;
#else
  spdlog::warn(
      "skillab was built without OpenCV: frames are written as PGM; no contact sheet or video");
#endif

  const bool progress = !a.no_progress && cli::stderr_is_tty();
  long topples = 0, grasps = 0, restores = 0;
  GroundTruth prev{};
  for (long t = 0; t <= steps; ++t) {
    std::string action = "reset";
    if (t > 0) {
      const Action act =
          random ? static_cast<Action>(policy_rng.below(kNumActions))
                 : script[static_cast<std::size_t>((t - 1) % static_cast<long>(script.size()))];
      sim->step(act);
      action = std::string(action_name(act));
    }
    sim->scene(scene);
    renderer->render(scene, obs);
    const GroundTruth g = sim->ground_truth();
    if (t > 0) {
      topples += g.cup_toppled && !prev.cup_toppled ? 1 : 0;
      grasps += g.cup_grasped && !prev.cup_grasped ? 1 : 0;
      restores += !g.cup_toppled && prev.cup_toppled && g.interactor_active ? 1 : 0;
    }
    prev = g;
    csv += csv_row(t, action, g, scene.time);

    char name[32];
    std::snprintf(name, sizeof name, "frame_%06ld", t);
#ifdef SKILLAB_HAVE_OPENCV
    const cv::Mat gray = side_by_side(obs, spec, a.scale);
    if (t % a.every == 0) write_png(out / "frames" / (std::string(name) + ".png"), gray);
    cv::Mat bgr;
    if (!a.no_video ||
        std::find(sheet_frames.begin(), sheet_frames.end(), t) != sheet_frames.end()) {
      cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
      put_caption(bgr, caption(t, action, g));
    }
    if (!a.no_video) {
      if (!video.isOpened()) {
        video.open((out / "video.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), a.fps,
                   bgr.size(), true);
        if (!video.isOpened())
          throw std::runtime_error("cannot open a MJPG video writer for " +
                                   (out / "video.avi").string());
      }
      video.write(bgr);
    }
    for (long f : sheet_frames)
      if (f == t) sheet.push_back(bgr.clone());
#else
    if (t % a.every == 0) write_pgm(out / "frames" / (std::string(name) + ".pgm"), obs, spec);
#endif
    if (progress && (t % 25 == 0 || t == steps))
      std::fprintf(stderr, "\rrender: step %ld/%ld  topples %ld  grasps %ld", t, steps, topples,
                   grasps);
  }
  if (progress) std::fprintf(stderr, "\n");
  write_file_atomic(out / "labels.csv", csv);

#ifdef SKILLAB_HAVE_OPENCV
  if (video.isOpened()) video.release();
  if (!sheet.empty()) {
    const int cols = std::min<int>(5, static_cast<int>(sheet.size()));
    const int rows = (static_cast<int>(sheet.size()) + cols - 1) / cols;
    const int tw = sheet[0].cols, th = sheet[0].rows, gap = 4;
    cv::Mat board(rows * (th + gap) + gap, cols * (tw + gap) + gap, CV_8UC3,
                  cv::Scalar(40, 40, 40));
    for (std::size_t i = 0; i < sheet.size(); ++i) {
      const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
      sheet[i].copyTo(board(cv::Rect(gap + c * (tw + gap), gap + r * (th + gap), tw, th)));
    }
    write_png(out / "contact_sheet.png", board);
  }
#endif
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "rendered " << steps << " steps (" << spec.cameras << " x " << spec.width << " x "
            << spec.height << " per frame) in " << std::fixed << std::setprecision(1) << secs
            << " s: " << topples << " topples, " << grasps << " grasps, " << restores
            << " restorations by the interactor\n"
            << "wrote " << (out / "frames").string() << "/, "
#ifdef SKILLAB_HAVE_OPENCV
            << (out / "contact_sheet.png").string() << ", "
            << (a.no_video ? std::string() : (out / "video.avi").string() + ", ")
#endif
            << (out / "labels.csv").string() << "\n";
  return 0;
}

cli::Command reg("render", 30, [](CLI::App& app) -> cli::Handler {
  auto* sub = app.add_subcommand(
      "render",
      "Run an exploration in the config's world and write what the robot sees: frames/ (PNG, the "
      "eyes "
      "side by side), contact_sheet.png, video.avi (MJPG) and labels.csv (ground truth per frame)");
  auto a = std::make_shared<RenderArgs>();
  a->config.add_to(sub);
  sub->add_option("--out", a->out, "Output directory")
      ->required()
      ->check(skillab::cli::non_empty_path());
  sub->add_option("--steps", a->steps,
                  "Control steps to run (default: 500 for the random policy, the file's length "
                  "for a policy file, which repeats when --steps is longer)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option(
      "--policy", a->policy,
      "random (all six actions uniform, seeded by the run seed) or a text file of action "
      "names, one per line (north, east, south, west, hand_close, hand_open)");
  sub->add_option("--start", a->start, "Start cell X Y (default: the grid's centre)")
      ->expected(2)
      ->delimiter(',');
  sub->add_option("--scale", a->scale, "Upscaling of the written images (nearest neighbour)");
  sub->add_option("--every", a->every, "Write every N-th frame as a PNG (the video has all)");
  sub->add_option("--fps", a->fps, "Frames per second of the video");
  sub->add_option("--sheet", a->sheet, "Frames on the contact sheet, evenly spaced");
  sub->add_flag("--no-video", a->no_video, "Do not write video.avi");
  sub->add_flag("--overwrite", a->overwrite,
                "Allow an output directory that holds a run: its files are removed first "
                "(refused if the directory holds anything else, as for skillab run)");
  sub->add_flag("--no-progress", a->no_progress, "Do not draw the progress line");
  return [a] { return run_render(*a); };
});

}  // namespace
