// Shows that `skillab render` runs an exploration in the grid world end to end: it writes one frame
// per step with both eyes side by side, a contact sheet, a video and labels.csv whose ground truth
// follows the world's rules; the same seed gives the same bytes; a bad policy file is a usage error
// (exit 2).
#include <gtest/gtest.h>

#include "support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using skillab::test::skillab_binary;
using skillab::test::TempDir;

struct Result {
  int code = -1;
  std::string output;
};

Result run(const std::string& args, const TempDir& tmp) {
  const std::string cmd = "SKILLAB_CACHE_DIR='" + (tmp.path / "cache").string() + "' '" +
                          skillab_binary().string() + "' " + args;
  Result r;
  const auto sh = skillab::test::run_shell(cmd);
  r.output = sh.output;
  r.code = sh.exit_code;
  return r;
}

using skillab::test::read_csv;
using skillab::test::read_text;

// Width and height from a PNG's IHDR chunk.
std::pair<int, int> png_size(const fs::path& p) {
  const std::string b = read_text(p);
  if (b.size() < 24 || b.compare(1, 3, "PNG") != 0) return {-1, -1};
  auto be32 = [&](std::size_t o) {
    return (static_cast<unsigned char>(b[o]) << 24) | (static_cast<unsigned char>(b[o + 1]) << 16) |
           (static_cast<unsigned char>(b[o + 2]) << 8) | static_cast<unsigned char>(b[o + 3]);
  };
  return {static_cast<int>(be32(16)), static_cast<int>(be32(20))};
}

const char* kWorld = "seed: 5\nsimulator: grid\nrenderer: sketch\nroadmap: grid_trm\n";

// A scripted exploration: the hand topples the cup, goes east, and the interactor puts the cup back
// after its (overridden) delay; every output is there, sized as configured, and the labels say so.
TEST(RenderCommand, ScriptedTopple) {
  TempDir tmp;
  const fs::path cfg = tmp.write("world.yaml", kWorld);
  std::string script = "# topple, then wait in the east\nwest\nWest\n";
  for (int i = 0; i < 3; ++i) script += "east\n";
  for (int i = 0; i < 10; ++i) script += (i % 2 ? "north\n" : "south\n");
  const fs::path policy = tmp.write("policy.txt", script);
  const fs::path out = tmp.path / "out";
  const Result r = run("render '" + cfg.string() +
                           "' 'simulator.interactor.delay=[6, 6]' simulator.interactor.arm_steps=3 "
                           "--policy '" +
                           policy.string() + "' --start 4,2 --scale 2 --out '" + out.string() + "'",
                       tmp);
  ASSERT_EQ(r.code, 0) << r.output;
  const int steps = 15;
  const auto rows = read_csv(out / "labels.csv");
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(steps + 2)) << r.output;  // header + frame 0..15
  ASSERT_EQ(rows[0][0], "frame");
  auto col = [&](const std::string& name) {
    for (std::size_t i = 0; i < rows[0].size(); ++i)
      if (rows[0][i] == name) return i;
    ADD_FAILURE() << "no column " << name;
    return std::size_t{0};
  };
  const std::size_t topple = col("cup_toppled"), inter = col("interactor_active"),
                    hx = col("hand_x"), action = col("action");
  EXPECT_EQ(rows[1][action], "reset");
  EXPECT_EQ(rows[1][hx], "4");
  EXPECT_EQ(rows[2][topple], "0");  // (3,2)
  EXPECT_EQ(rows[3][topple], "1");  // (2,2): the cup's cell
  EXPECT_EQ(rows[3][action], "west");
  // Toppled at step 2, delay 6: the interactor acts at step 8 (the hand is east since step 5).
  EXPECT_EQ(rows[1 + 7][inter], "0");
  EXPECT_EQ(rows[1 + 8][inter], "1");
  EXPECT_EQ(rows[1 + 9][topple], "0");  // restored at arm step (3 - 1) / 2 = 1
  EXPECT_EQ(rows[1 + 11][inter], "0");
  EXPECT_EQ(rows.back()[topple], "0");

#ifdef RENDER_TEST_OPENCV
  for (int t = 0; t <= steps; ++t) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", t);
    const auto size = png_size(out / "frames" / name);
    ASSERT_EQ(size, std::make_pair(2 * 100 * 2, 75 * 2)) << name;  // both eyes, scale 2
  }
  EXPECT_GT(png_size(out / "contact_sheet.png").first, 400);
  const std::string video = read_text(out / "video.avi");
  ASSERT_GT(video.size(), 1000u);
  EXPECT_EQ(video.substr(0, 4), "RIFF");
  // The frames change when the cup topples (and the hand moves).
  EXPECT_NE(read_text(out / "frames" / "frame_000001.png"),
            read_text(out / "frames" / "frame_000002.png"));
#else
  EXPECT_TRUE(fs::exists(out / "frames" / "frame_000000.pgm"));
#endif
  EXPECT_NE(r.output.find("1 topples"), std::string::npos) << r.output;
}

// The random policy with the same seed writes the same labels and the same frames.
TEST(RenderCommand, SameSeedSameBytes) {
  TempDir tmp;
  const fs::path cfg = tmp.write("world.yaml", kWorld);
  std::string a_out = (tmp.path / "a").string(), b_out = (tmp.path / "b").string();
  for (const auto& out : {a_out, b_out}) {
    const Result r = run(
        "render '" + cfg.string() + "' --steps 40 --scale 1 --no-video --out '" + out + "'", tmp);
    ASSERT_EQ(r.code, 0) << r.output;
  }
  EXPECT_EQ(read_text(fs::path(a_out) / "labels.csv"), read_text(fs::path(b_out) / "labels.csv"));
#ifdef RENDER_TEST_OPENCV
  EXPECT_EQ(read_text(fs::path(a_out) / "frames" / "frame_000040.png"),
            read_text(fs::path(b_out) / "frames" / "frame_000040.png"));
#endif
  const Result c =
      run("render '" + cfg.string() + "' --seed 6 --steps 40 --scale 1 --no-video --out '" +
              (tmp.path / "c").string() + "'",
          tmp);
  ASSERT_EQ(c.code, 0) << c.output;
  EXPECT_NE(read_text(fs::path(a_out) / "labels.csv"), read_text(tmp.path / "c" / "labels.csv"));
}

// A policy file with an unknown action is a usage error naming the file and line; so is a start
// cell off the grid.
TEST(RenderCommand, BadInput) {
  TempDir tmp;
  const fs::path cfg = tmp.write("world.yaml", kWorld);
  const fs::path policy = tmp.write("bad.txt", "north\njump\n");
  Result r = run("render '" + cfg.string() + "' --policy '" + policy.string() + "' --out '" +
                     (tmp.path / "o").string() + "'",
                 tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.txt:2"), std::string::npos) << r.output;
  r = run("render '" + cfg.string() + "' --start 10,0 --out '" + (tmp.path / "o").string() + "'",
          tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("off the"), std::string::npos) << r.output;
}

}  // namespace
