// Renders the grid world with renderer `osmesa` inside the real `skillab` process (`skillab
// render`): the frames are not black, and the cup, found as the pixels that change when only its
// shade changes, stands out from the table around it in both eyes.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "support.hpp"

namespace fs = std::filesystem;

namespace {

constexpr int kWidth = 100, kHeight = 75;  // renderer osmesa's defaults (the paper's eyes)

/// Runs `skillab render` on the test's world config with the given extra overrides; returns the
/// output directory.
fs::path render(const fs::path& root, const std::string& name, const std::string& extra) {
  const fs::path out = root / name;
  const std::string cmd = std::string("\"") + SKILLAB_EXE + "\" render \"" + RENDER_OSMESA_CONFIG +
                          "\" simulator=grid renderer=osmesa roadmap=grid_trm " + extra +
                          " --steps 2 --scale 1 --no-video --no-progress --out \"" + out.string() +
                          "\" > \"" + (root / (name + ".log")).string() + "\" 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream log(root / (name + ".log"));
  std::stringstream text;
  text << log.rdbuf();
  EXPECT_EQ(rc, 0) << cmd << "\n" << text.str();
  return out;
}

/// The first frame (both eyes side by side), as floats in [0, 1].
cv::Mat first_frame(const fs::path& out) {
  cv::Mat img = cv::imread((out / "frames" / "frame_000000.png").string(), cv::IMREAD_GRAYSCALE);
  if (img.empty())
    img = cv::imread((out / "frames" / "frame_000000.pgm").string(), cv::IMREAD_GRAYSCALE);
  cv::Mat f;
  if (!img.empty()) img.convertTo(f, CV_32F, 1.0 / 255.0);
  return f;
}

using skillab::test::read_text;

// Each eye's image has real content (bright pixels and contrast), and the cup region (the pixels
// that change when only the cup's shade changes) is cup-sized and differs from the table around it.
TEST(RenderOsmesa, FramesShowTheCupOnTheTable) {
  const fs::path root =
      fs::temp_directory_path() / ("skillab_render_osmesa_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  ::setenv("SKILLAB_CACHE_DIR", (root / "cache").c_str(), 1);

  const fs::path bright = render(root, "bright_cup", "");
  const fs::path dark = render(root, "dark_cup", "simulator.cup.shade=0.05");
  EXPECT_NE(read_text(bright / "config.yaml").find("plugin: osmesa"), std::string::npos);
  const cv::Mat a = first_frame(bright), b = first_frame(dark);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  ASSERT_EQ(a.cols, 2 * kWidth);
  ASSERT_EQ(a.rows, kHeight);

  for (int eye = 0; eye < 2; ++eye) {
    const cv::Rect half(eye * kWidth, 0, kWidth, kHeight);
    const cv::Mat ea = a(half), eb = b(half);
    double lo = 0, hi = 0;
    cv::minMaxLoc(ea, &lo, &hi);
    cv::Scalar mean, sd;
    cv::meanStdDev(ea, mean, sd);
    EXPECT_GT(hi, 0.3) << "eye " << eye << ": the frame is black";
    EXPECT_GT(sd[0], 0.03) << "eye " << eye << ": the frame is flat";

    cv::Mat diff, cup;
    cv::absdiff(ea, eb, diff);
    cv::compare(diff, 10.0 / 255.0, cup, cv::CMP_GT);  // 8-bit mask of the cup
    const int n = cv::countNonZero(cup);
    EXPECT_GE(n, 10) << "eye " << eye << ": the cup is not visible";
    EXPECT_LE(n, kWidth * kHeight / 10) << "eye " << eye << ": more than the cup changed";
    if (n == 0) continue;
    cv::Mat grown, ring;
    cv::dilate(cup, grown, cv::Mat::ones(3, 3, CV_8U), cv::Point(-1, -1), 3);
    cv::bitwise_and(grown, ~cup, ring);
    // The table around the cup is one flat gray; the cup has a lit top and a shaded side.
    const double table = cv::mean(ea, ring)[0];
    cv::Mat off_table;
    cv::compare(cv::abs(ea - table), 0.04, off_table, cv::CMP_GT);
    cv::bitwise_and(off_table, cup, off_table);
    double cup_lo = 0, cup_hi = 0;
    cv::minMaxLoc(ea, &cup_lo, &cup_hi, nullptr, nullptr, cup);
    EXPECT_GE(cv::countNonZero(off_table), 0.6 * n)
        << "eye " << eye << ": the cup's pixels look like the table (" << table << ")";
    EXPECT_GT(cup_hi, table + 0.2) << "eye " << eye << ": no lit cup top above the table";
  }
  fs::remove_all(root);
}

}  // namespace
