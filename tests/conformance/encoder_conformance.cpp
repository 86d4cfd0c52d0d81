// The encoder contract, run on one encoder plugin (or encoder stage): its group file, unknown keys,
// determinism by seed, and the save/load round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "conformance.hpp"
#include "skillab/encoder.hpp"
#include "skillab/rng.hpp"

namespace skillab::conformance {
namespace {

constexpr int kDim = 16;      // even: a histogram stage splits it into two camera parts
constexpr int kTrain = 1200;  // past batch_sfa's first refit (500) and kurtosis_select's warm-up

/// A 16-value stream in [0, 1]: a slow two-state cause, a sine and noise, mixed per dimension.
class Stream {
 public:
  explicit Stream(std::uint64_t seed) : rng_(seed) {}
  Eigen::VectorXf next() {
    if (rng_.bernoulli(0.02)) on_ = !on_;
    const double slow = std::sin(0.05 * static_cast<double>(t_++));
    Eigen::VectorXf x(kDim);
    for (int i = 0; i < kDim; ++i) {
      const double v = 0.5 + 0.15 * (on_ ? 1.0 : -1.0) * (i % 3 == 0 ? 1.0 : 0.3) +
                       0.1 * slow * ((i % 4) - 1.5) / 1.5 + 0.08 * rng_.normal();
      x(i) = static_cast<float>(std::clamp(v, 0.0, 1.0));
    }
    return x;
  }

 private:
  Rng rng_;
  bool on_ = false;
  long t_ = 0;
};

std::shared_ptr<Encoder> make_encoder(const Subject& s, std::uint64_t seed) {
  return make<Encoder>(s.name, section_for(s), seed, "encoder");
}

/// Every output of `enc` on `n` samples of `stream` (update() when `learn`, else encode()).
std::vector<Eigen::VectorXd> run(Encoder& enc, Stream& stream, int n, bool learn) {
  std::vector<Eigen::VectorXd> out;
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXf x = stream.next();
    out.push_back(learn ? enc.update(x, i > 0) : enc.encode(x));
  }
  return out;
}

/// True when two output sequences are bitwise equal; reports the first difference.
::testing::AssertionResult same_outputs(const std::vector<Eigen::VectorXd>& a,
                                        const std::vector<Eigen::VectorXd>& b) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << "different lengths";
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].size() != b[i].size() || a[i] != b[i])
      return ::testing::AssertionFailure() << "output " << i << " differs: [" << a[i].transpose()
                                           << "] vs [" << b[i].transpose() << "]";
  return ::testing::AssertionSuccess();
}

class EncoderConformance : public ::testing::TestWithParam<Subject> {};

// The shipped group file names this plugin and creates it, and each of its keys is accepted alone.
TEST_P(EncoderConformance, GroupFileCreatesThePlugin) {
  expect_group_file_valid<Encoder>(GetParam(), "encoder");
}

// An unknown or misspelt key is a ConfigError whose message names the key.
TEST_P(EncoderConformance, UnknownKeyIsAConfigErrorNamingIt) {
  expect_unknown_keys_rejected<Encoder>(GetParam(), "encoder");
}

// After initialize(), update() and encode() give finite outputs of output_dim() values.
TEST_P(EncoderConformance, OutputsHaveTheDeclaredSize) {
  auto enc = make_encoder(GetParam(), 1);
  enc->initialize(kDim);
  EXPECT_EQ(enc->input_dim(), kDim);
  ASSERT_GT(enc->output_dim(), 0);
  Stream stream(7);
  for (const Eigen::VectorXd& y : run(*enc, stream, kTrain, true)) {
    ASSERT_EQ(y.size(), enc->output_dim());
    ASSERT_TRUE(y.allFinite()) << y.transpose();
  }
  for (const Eigen::VectorXd& y : run(*enc, stream, 50, false)) {
    ASSERT_EQ(y.size(), enc->output_dim());
    ASSERT_TRUE(y.allFinite()) << y.transpose();
  }
  EXPECT_TRUE(std::isfinite(enc->progress()));
}

// Two instances with the same seed fed the same samples give bitwise identical outputs (learning
// and applying), and the same progress.
TEST_P(EncoderConformance, SameSeedSameOutputs) {
  auto a = make_encoder(GetParam(), 11), b = make_encoder(GetParam(), 11);
  a->initialize(kDim);
  b->initialize(kDim);
  Stream sa(3), sb(3);
  EXPECT_TRUE(same_outputs(run(*a, sa, kTrain, true), run(*b, sb, kTrain, true)));
  EXPECT_TRUE(same_outputs(run(*a, sa, 100, false), run(*b, sb, 100, false)));
  EXPECT_EQ(a->progress(), b->progress());
}

// A different seed changes the outputs of an encoder that draws from its seed (run only for
// those); a deterministic one is only required to stay finite.
TEST_P(EncoderConformance, DifferentSeedDiffersWhenSeeded) {
  if (!GetParam().seeded) GTEST_SKIP() << GetParam().name << " is deterministic";
  auto a = make_encoder(GetParam(), 11), b = make_encoder(GetParam(), 12);
  a->initialize(kDim);
  b->initialize(kDim);
  Stream sa(3), sb(3);
  EXPECT_FALSE(same_outputs(run(*a, sa, kTrain, true), run(*b, sb, kTrain, true)));
}

// A trained encoder saved and loaded into a fresh instance gives bitwise identical outputs on new
// samples, applying and learning on.
TEST_P(EncoderConformance, SaveLoadRoundTripGivesIdenticalOutputs) {
  auto trained = make_encoder(GetParam(), 5);
  trained->initialize(kDim);
  Stream stream(9);
  run(*trained, stream, kTrain, true);
  std::stringstream saved;
  trained->save(saved);

  auto fresh = make_encoder(GetParam(), 5);
  saved.seekg(0);
  fresh->load(saved);
  EXPECT_EQ(fresh->input_dim(), trained->input_dim());
  EXPECT_EQ(fresh->output_dim(), trained->output_dim());
  Stream s1(21), s2(21);
  EXPECT_TRUE(same_outputs(run(*trained, s1, 100, false), run(*fresh, s2, 100, false)))
      << "encode() after load";
  // Learning on continues from the same state (the first sample does not follow the saved ones).
  EXPECT_TRUE(same_outputs(run(*trained, s1, 300, true), run(*fresh, s2, 300, true)))
      << "update() after load";
}

// load() of corrupt data (garbage, or a save cut short) throws std::runtime_error.
TEST_P(EncoderConformance, LoadRejectsCorruptData) {
  auto trained = make_encoder(GetParam(), 5);
  trained->initialize(kDim);
  Stream stream(9);
  run(*trained, stream, 200, true);
  std::stringstream saved;
  trained->save(saved);
  const std::string bytes = saved.str();
  ASSERT_FALSE(bytes.empty());
  {
    std::istringstream garbage("this is not a saved encoder\n1 2 3\n");
    auto fresh = make_encoder(GetParam(), 5);
    EXPECT_THROW(fresh->load(garbage), std::runtime_error);
  }
  {
    std::istringstream cut(bytes.substr(0, bytes.size() / 2));
    auto fresh = make_encoder(GetParam(), 5);
    EXPECT_THROW(fresh->load(cut), std::runtime_error);
  }
}

INSTANTIATE_TEST_SUITE_P(SKILLAB_CONFORMANCE_ID, EncoderConformance, ::testing::Values(subject()));

}  // namespace
}  // namespace skillab::conformance
