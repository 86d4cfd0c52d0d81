// Tests of the `kurtosis_select` encoder stage (loaded from its shared object) against
// hand-computed kurtoses.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <tuple>

#include "plugin_fixture.hpp"
#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/loader.hpp"

namespace skillab {
namespace {

std::shared_ptr<Encoder> make(const std::string& yaml) {
  return test::make_plugin<Encoder>("kurtosis_select", yaml, "encoder");
}

// Sample t (from 1): input 0 cycles 0, 1, 2, 3 (excess kurtosis 2.5625 / 1.25² − 3 = −1.36),
// input 1 alternates +1, −1 (excess kurtosis 1 / 1² − 3 = −2).
Eigen::VectorXf sample(int t) {
  Eigen::VectorXf x(2);
  x << static_cast<float>((t - 1) % 4), t % 2 ? 1.0f : -1.0f;
  return x;
}

TEST(KurtosisSelect, PassesOnTheLowestKurtosisInputAfterTheWarmup) {
  // Shows: for the first three samples (warm-up 4) the output is input 0; from the fourth, when
  // the running moments are exact over one cycle (−1.36 against −2), it is input 1, unchanged.
  auto e = make("warmup: 4\nhysteresis: 0.3\n");
  e->initialize(2);
  EXPECT_EQ(e->output_dim(), 1);
  for (int t = 1; t <= 3; ++t) EXPECT_EQ(e->update(sample(t), true)(0), sample(t)(0)) << t;
  for (int t = 4; t <= 12; ++t) EXPECT_EQ(e->update(sample(t), true)(0), sample(t)(1)) << t;
  EXPECT_EQ(e->encode(sample(5))(0), 1.0);
}

TEST(KurtosisSelect, HysteresisKeepsTheCurrentChoice) {
  // Shows: with a hysteresis of 1.0, −2 is not below −1.36 − 1.0, so input 0 stays chosen.
  auto e = make("warmup: 4\nhysteresis: 1.0\n");
  e->initialize(2);
  for (int t = 1; t <= 12; ++t) EXPECT_EQ(e->update(sample(t), true)(0), sample(t)(0)) << t;
}

TEST(KurtosisSelect, SaveLoadKeepsTheChoiceAndChecksParameters) {
  // Shows: a loaded state continues with the same choice; another window is refused by name.
  auto a = make("warmup: 4\n");
  a->initialize(2);
  for (int t = 1; t <= 8; ++t) a->update(sample(t), true);
  std::stringstream s;
  a->save(s);
  auto b = make("warmup: 4\n");
  b->load(s);
  EXPECT_EQ(b->encode(sample(2))(0), -1.0);
  std::stringstream s2;
  a->save(s2);
  auto c = make("warmup: 4\nwindow: 10\n");
  try {
    c->load(s2);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("window"), std::string::npos) << e.what();
  }
}

TEST(KurtosisSelect, LoadRefusesCountsThatAreNotWholeNumbersInRange) {
  // Shows: the counts are written as doubles; a sample count of 1e300 (beyond an int64) or a
  // dimension of 1.5 is a corrupt state named by its field, not a conversion out of range.
  auto a = make("warmup: 4\n");
  a->initialize(2);
  for (int t = 1; t <= 8; ++t) a->update(sample(t), true);
  std::stringstream s;
  a->save(s);
  const std::string good = s.str();
  // After the header (tag length, tag, version) and window, warmup, hysteresis: dim, n, chosen.
  const std::size_t dim_at = 8 + std::string("kurtosis_select").size() + 8 + 3 * 8;
  for (const auto& [at, value, field] :
       {std::tuple<std::size_t, double, std::string>{dim_at + 8, 1e300, "sample count"},
        {dim_at, 1.5, "input dimension"}}) {
    std::string bytes = good;
    std::memcpy(bytes.data() + at, &value, 8);
    std::stringstream in(bytes);
    try {
      make("warmup: 4\n")->load(in);
      ADD_FAILURE() << "no exception for " << field;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}

TEST(KurtosisSelect, BadConfigNamesFileLineAndColumn) {
  // Shows: a window below 1 and an unknown key are errors at their place.
  for (const auto& [yaml, where] :
       {std::pair<std::string, std::string>{"window: 0\n", "test.yaml:1:9"},
        {"warmup: 3\nhysterisis: 1\n", "test.yaml:2"}}) {
    try {
      make(yaml);
      ADD_FAILURE() << "no error for " << yaml;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace skillab
