// Tests of the `histogram` encoder stage (loaded from its shared object) against hand-computed
// histograms.
#include <gtest/gtest.h>

#include <memory>
#include <sstream>
#include <string>

#include "plugin_fixture.hpp"
#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/loader.hpp"

namespace skillab {
namespace {

std::shared_ptr<Encoder> make(const std::string& yaml) {
  return test::make_plugin<Encoder>("histogram", yaml, "encoder");
}

Eigen::VectorXf vec(std::initializer_list<float> v) { return test::floats(v); }

void expect_near(const Eigen::VectorXd& got, std::initializer_list<double> want) {
  ASSERT_EQ(got.size(), static_cast<Eigen::Index>(want.size()));
  Eigen::Index i = 0;
  for (double w : want) {
    EXPECT_NEAR(got(i), w, 1e-12) << "bin " << i;
    ++i;
  }
}

TEST(Histogram, HardBinsCountEachPartsValuesAsShares) {
  // Shows: two parts of four values, four bins on [0, 1]: each value lands in floor(4 v), the top
  // of the range in the last bin, and each part's bins sum to 1.
  auto e = make("bins: 4\nparts: 2\n");
  e->initialize(8);
  EXPECT_EQ(e->output_dim(), 8);
  const Eigen::VectorXd h = e->update(vec({0.0f, 0.3f, 0.6f, 0.9f, 0.1f, 0.1f, 0.99f, 1.0f}), true);
  expect_near(h, {0.25, 0.25, 0.25, 0.25, 0.5, 0.0, 0.0, 0.5});
}

TEST(Histogram, LinearBinningSplitsBetweenTheNearestCentres) {
  // Shows: with bin centres at 0.125, 0.375, 0.625, 0.875, 0.25 is split half and half between bins
  // 0 and 1, 0.5 between bins 1 and 2, 0.8125 a quarter to bin 2 and three quarters to bin 3, and
  // 0 (below the first centre) all to bin 0.
  auto e = make("bins: 4\nparts: 1\nbinning: linear\n");
  e->initialize(4);
  const Eigen::VectorXd h = e->encode(vec({0.0f, 0.25f, 0.5f, 0.8125f}));
  expect_near(h, {0.25 + 0.125, 0.125 + 0.125, 0.125 + 0.0625, 0.1875});
}

TEST(Histogram, ValuesOutsideTheRangeGoToTheEdgeBins) {
  // Shows: on range [-1, 1] with 2 bins, -3 counts in bin 0 and 7 in bin 1.
  auto e = make("bins: 2\nparts: 1\nrange: [-1, 1]\n");
  e->initialize(4);
  expect_near(e->encode(vec({-3.0f, -0.5f, 0.5f, 7.0f})), {0.5, 0.5});
}

TEST(Histogram, ValuesFarOutsideTheRangeGoToTheEdgeBins) {
  // Shows: values beyond any int in bin units (1e30 and -1e30 on [0, 1], hard and linear binning)
  // still go to the top and the bottom bin.
  for (const char* binning : {"hard", "linear"}) {
    auto e = make(std::string("bins: 4\nparts: 1\nbinning: ") + binning + "\n");
    e->initialize(4);
    expect_near(e->encode(vec({1e30f, 1e30f, 1e30f, -1e30f})), {0.25, 0.0, 0.0, 0.75});
  }
}

TEST(Histogram, ShiftingAnImageLeavesItsHistogramUnchanged) {
  // Shows the point of the stage: an image and the same image shifted by two pixels (wrapping) give
  // the same output, while changing one pixel's gray level changes it.
  auto e = make("bins: 8\nparts: 2\n");
  e->initialize(20);
  Eigen::VectorXf a(20), b(20);
  for (int i = 0; i < 20; ++i) a(i) = static_cast<float>((i * 7) % 10) / 10.0f;
  for (int p = 0; p < 2; ++p)
    for (int i = 0; i < 10; ++i) b(p * 10 + (i + 2) % 10) = a(p * 10 + i);
  EXPECT_EQ(e->encode(a), e->encode(b));
  b(3) = 0.95f;
  EXPECT_NE(e->encode(a), e->encode(b));
}

TEST(Histogram, InputsThatDoNotSplitIntoPartsAreRefused) {
  // Shows: 15 values cannot be two cameras' images; the message says how to fix it.
  auto e = make("parts: 2\n");
  try {
    e->initialize(15);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("parts"), std::string::npos) << ex.what();
  }
}

TEST(Histogram, BadConfigNamesFileLineAndColumn) {
  // Shows: an empty range, an unknown binning and an unknown key are errors at their place.
  auto expect_error = [](const std::string& yaml, const std::string& where) {
    test::expect_config_error(make, yaml, where);
  };
  expect_error("bins: 4\nrange: [1, 0]\n", "test.yaml:2:8");
  expect_error("binning: soft\n", "test.yaml:1:10");
  expect_error("bins: 4\nbinz: 3\n", "test.yaml:2");
  expect_error("bins: 1\n", "test.yaml:1:7");
}

TEST(Histogram, SaveLoadChecksTheParameters) {
  // Shows: a state loads into the same configuration (same outputs) and is refused, naming the
  // parameter, by one with another bin count.
  auto a = make("bins: 4\n");
  a->initialize(8);
  std::stringstream s;
  a->save(s);
  auto b = make("bins: 4\n");
  b->load(s);
  EXPECT_EQ(b->input_dim(), 8);
  const Eigen::VectorXf x = vec({0.0f, 0.3f, 0.6f, 0.9f, 0.1f, 0.1f, 0.99f, 1.0f});
  EXPECT_EQ(a->encode(x), b->encode(x));
  std::stringstream s2;
  a->save(s2);
  auto c = make("bins: 8\n");
  try {
    c->load(s2);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bins 4"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace skillab
