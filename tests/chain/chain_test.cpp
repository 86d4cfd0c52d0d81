// Tests of encoder chains (core/src/encoder_chain.cpp) through Components, with the real
// `histogram` and `incsfa` plugins.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "skillab/components.hpp"
#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/encoder_chain.hpp"
#include "skillab/rng.hpp"

namespace skillab {
namespace {

struct Made {
  ConfigNode root;
  std::unique_ptr<Components> comps;
  std::shared_ptr<Encoder> encoder;
  std::string name;
};

Made make(const std::string& yaml, std::uint64_t seed = 3) {
  Made m;
  m.root = ConfigNode::parse(yaml, "test.yaml");
  m.comps = std::make_unique<Components>(m.root, seed, std::filesystem::temp_directory_path());
  m.name = m.comps->plugin_name(PluginKind::Encoder);
  m.encoder = m.comps->make<Encoder>("main");
  return m;
}

// Two 50-pixel "eyes": a bright patch whose size follows a slow two-state cause, at a position that
// moves every sample, over seeded noise.
std::vector<Eigen::VectorXf> stream(int n, std::uint64_t seed,
                                    std::vector<bool>* states = nullptr) {
  Rng rng(seed);
  std::vector<Eigen::VectorXf> out;
  bool on = false;
  for (int t = 0; t < n; ++t) {
    if (rng.uniform() < 0.02) on = !on;
    const int shift = static_cast<int>(rng.below(30));
    Eigen::VectorXf x(100);
    for (int i = 0; i < 100; ++i) x(i) = static_cast<float>(0.2 + 0.05 * rng.uniform());
    for (int p = 0; p < 2; ++p)
      for (int i = 0; i < (on ? 15 : 5); ++i) x(p * 50 + shift + i) = 0.9f;
    out.push_back(x);
    if (states) states->push_back(on);
  }
  return out;
}

const char* kChain = R"(
encoder:
  plugin: chain
  stages: [histogram, incsfa]
  histogram: {bins: 8}
  incsfa: {max_whitening_dim: 4}
)";

TEST(EncoderChain, IsNamedByItsStagesPlugins) {
  // Shows: the chain's name (what a stored abstraction records) lists its stages' plugins in order,
  // aliases resolved, and a section without `plugin: chain` is still a plain encoder.
  EXPECT_EQ(make(kChain).name, "chain(histogram,incsfa)");
  EXPECT_EQ(make("encoder: {plugin: chain, stages: [h, incsfa], h: {plugin: histogram}}").name,
            "chain(histogram,incsfa)");
  EXPECT_EQ(make("encoder: {plugin: chain, stages: [{plugin: histogram, bins: 4}, incsfa]}").name,
            "chain(histogram,incsfa)");
  const Made plain = make("encoder: {plugin: incsfa}");
  EXPECT_EQ(plain.name, "incsfa");
  EXPECT_EQ(std::dynamic_pointer_cast<EncoderChain>(plain.encoder), nullptr);
}

TEST(EncoderChain, AChainOfOneIsThePlainEncoder) {
  // Shows: `stages: [incsfa]` gives bit-identical outputs to `plugin: incsfa` under the same run
  // seed (stage 0 gets the plain encoder's seed).
  Made chain = make("encoder: {plugin: chain, stages: [incsfa], incsfa: {max_whitening_dim: 4}}");
  Made plain = make("encoder: {plugin: incsfa, max_whitening_dim: 4}");
  chain.encoder->initialize(100);
  plain.encoder->initialize(100);
  const auto xs = stream(400, 7);
  for (std::size_t t = 0; t < xs.size(); ++t)
    ASSERT_EQ(chain.encoder->update(xs[t], t > 0), plain.encoder->update(xs[t], t > 0)) << t;
  EXPECT_EQ(chain.encoder->encode(xs[0]), plain.encoder->encode(xs[0]));
  EXPECT_EQ(chain.encoder->progress(), plain.encoder->progress());
}

TEST(EncoderChain, UpdatePassesEachSampleDownTheChain) {
  // Shows: the chain's output equals a histogram stage and an incsfa stage made by hand with the
  // chain's seeds and fed one after the other; dimensions follow the stages (100 -> 16 -> 1).
  Made chain = make(kChain);
  Made hist = make("encoder: {plugin: histogram, bins: 8}");
  const std::uint64_t stage1 = derive_seed(derive_seed(3, "encoder/main"), "stage1");
  const ConfigNode sfa_cfg = ConfigNode::parse("max_whitening_dim: 4", "x.yaml");
  PluginArgs args;
  args.config = &sfa_cfg;
  args.section = "encoder.incsfa";
  args.seed = stage1;
  auto sfa = chain.comps->loader().create<Encoder>("incsfa", args);
  chain.encoder->initialize(100);
  hist.encoder->initialize(100);
  sfa->initialize(16);
  auto* c = dynamic_cast<EncoderChain*>(chain.encoder.get());
  ASSERT_NE(c, nullptr);
  ASSERT_EQ(c->size(), 2u);
  EXPECT_EQ(c->stage(0).encoder->output_dim(), 16);
  EXPECT_EQ(chain.encoder->output_dim(), 1);
  const auto xs = stream(300, 8);
  std::vector<Eigen::VectorXd> outs;
  for (std::size_t t = 0; t < xs.size(); ++t) {
    const Eigen::VectorXd h = hist.encoder->update(xs[t], t > 0);
    const Eigen::VectorXd want = sfa->update(h.cast<float>(), t > 0);
    const Eigen::VectorXd got = c->update_stages(xs[t], t > 0, outs);
    ASSERT_EQ(got, want) << t;
    ASSERT_EQ(outs[0], h);
  }
  c->encode_stages(xs[5], outs);
  EXPECT_EQ(outs[1], sfa->encode(hist.encoder->encode(xs[5]).cast<float>()));
}

TEST(EncoderChain, FindsTheCauseThatMovesWithTheView) {
  // Shows why the chain exists: the patch's position changes every sample, its size only with the
  // slow cause; after 3,000 samples the chain's single output separates the two states on held-out
  // samples (sign agreement >= 0.95).
  Made chain = make(kChain);
  chain.encoder->initialize(100);
  std::vector<bool> on;
  const auto xs = stream(4000, 11, &on);
  for (int t = 0; t < 3000; ++t) chain.encoder->update(xs[t], t > 0);
  int agree = 0;
  for (int t = 3000; t < 4000; ++t) {
    agree += (chain.encoder->encode(xs[t])(0) > 0) == on[static_cast<std::size_t>(t)];
  }
  const double a = agree / 1000.0;
  EXPECT_GE(std::max(a, 1.0 - a), 0.95);
}

TEST(EncoderChain, SavesAndLoadsWhole) {
  // Shows: a trained chain written by save() and read into a fresh chain of the same config gives
  // bit-identical encode() and continued update().
  Made a = make(kChain);
  a.encoder->initialize(100);
  const auto xs = stream(600, 9);
  for (int t = 0; t < 500; ++t) a.encoder->update(xs[t], t > 0);
  std::stringstream s;
  a.encoder->save(s);
  Made b = make(kChain);
  b.encoder->load(s);
  EXPECT_EQ(b.encoder->input_dim(), 100);
  EXPECT_EQ(b.encoder->output_dim(), 1);
  for (int t = 500; t < 600; ++t) {
    ASSERT_EQ(a.encoder->encode(xs[t]), b.encoder->encode(xs[t]));
    ASSERT_EQ(a.encoder->update(xs[t], true), b.encoder->update(xs[t], true));
  }
}

std::string load_error(const std::string& from, const std::string& into) {
  Made a = make(from);
  a.encoder->initialize(100);
  const auto xs = stream(50, 1);
  for (int t = 0; t < 50; ++t) a.encoder->update(xs[t], t > 0);
  std::stringstream s;
  a.encoder->save(s);
  Made b = make(into);
  try {
    b.encoder->load(s);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(loaded)";
}

TEST(EncoderChain, LoadRefusesAnotherChainOrStageParameter) {
  // Shows: a state is refused, with a message that names what differs, by a chain with other stage
  // plugins, by one whose stage has another parameter, by a plain encoder and (the other way round)
  // a plain encoder's state by a chain.
  const std::string other_plugin =
      load_error(kChain, "encoder: {plugin: chain, stages: [histogram, batch_sfa]}");
  EXPECT_NE(other_plugin.find("chain(histogram,incsfa)"), std::string::npos) << other_plugin;
  EXPECT_NE(other_plugin.find("chain(histogram,batch_sfa)"), std::string::npos) << other_plugin;
  const std::string other_param = load_error(
      kChain, "encoder: {plugin: chain, stages: [histogram, incsfa], histogram: {bins: 8}}");
  EXPECT_NE(other_param.find("stage 2 (incsfa)"), std::string::npos) << other_param;
  EXPECT_NE(other_param.find("max_whitening_dim"), std::string::npos) << other_param;
  const std::string other_bins =
      load_error(kChain,
                 "encoder: {plugin: chain, stages: [histogram, incsfa], histogram: {bins: 16}, "
                 "incsfa: {max_whitening_dim: 4}}");
  EXPECT_NE(other_bins.find("stage 1 (histogram)"), std::string::npos) << other_bins;
  const std::string plain_into_chain = load_error("encoder: {plugin: incsfa}", kChain);
  EXPECT_NE(plain_into_chain.find("single encoder"), std::string::npos) << plain_into_chain;
  EXPECT_NE(load_error(kChain, "encoder: {plugin: incsfa}"), "(loaded)");
}

TEST(EncoderChain, LoadRefusesAStageSizeItsBytesCannotHold) {
  // Shows: a stage claiming 10^12 bytes in a state of a few kilobytes is refused, naming the stage
  // and the sizes, before the bytes are allocated (it used to be std::bad_alloc).
  Made a = make(kChain);
  a.encoder->initialize(100);
  const auto xs = stream(50, 1);
  for (int t = 0; t < 50; ++t) a.encoder->update(xs[t], t > 0);
  std::stringstream s;
  a.encoder->save(s);
  std::string bytes = s.str();
  const std::size_t at = bytes.find("\nhistogram ") + std::string("\nhistogram ").size();
  bytes.replace(at, bytes.find('\n', at) - at, "1000000000000");
  std::stringstream in(bytes);
  Made b = make(kChain);
  try {
    b.encoder->load(in);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("stage 1 claims 1000000000000 bytes"), std::string::npos)
        << e.what();
  }
}

TEST(EncoderChain, BadChainConfigNamesFileLineAndColumn) {
  // Shows: each malformed chain section is a ConfigError at the offending place.
  auto expect_error = [](const std::string& yaml, const std::string& where,
                         const std::string& words) {
    try {
      make(yaml);
      ADD_FAILURE() << "no error for " << yaml;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  expect_error("encoder:\n  plugin: chain\n", "test.yaml:2:3", "stages");
  expect_error("encoder:\n  plugin: chain\n  stages: []\n", "test.yaml:3:11", "non-empty");
  expect_error("encoder:\n  plugin: chain\n  stages: [histogram, chain]\n", "test.yaml:3:23",
               "cannot itself be a chain");
  expect_error("encoder:\n  plugin: chain\n  stages: [incsfa, incsfa]\n", "test.yaml:3:20",
               "listed twice");
  expect_error("encoder:\n  plugin: chain\n  stages: [histogram, incsfa]\n  incfsa: {}\n",
               "test.yaml:4", "incsfa");
  expect_error("encoder:\n  plugin: chain\n  stages: [histogram]\n  histogram: {bins: 1}\n",
               "test.yaml:4:21", "bins");
  expect_error("encoder:\n  plugin: chain\n  stages: [{bins: 3}]\n", "test.yaml:3:12", "plugin");
  expect_error("encoder:\n  plugin: chain\n  stages: [histogram]\n  histogram: 3\n",
               "test.yaml:4:14", "map");
}

TEST(EncoderChain, AStageTheInputCannotFeedIsNamed) {
  // Shows: initialize() names the stage whose input dimension is wrong.
  Made m = make("encoder: {plugin: chain, stages: [histogram, incsfa], histogram: {parts: 3}}");
  try {
    m.encoder->initialize(100);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("stage 1 (histogram)"), std::string::npos) << e.what();
  }
}

// |correlation| of the chain's output with a hidden slow sign c over the second half of 20,000
// samples of 12 inputs: x0 = r and x1 = r c (r a fresh random sign each step, c flipping with
// probability 0.01) plus ten noise inputs of standard deviation 0.3. Only the product x0 x1 is
// slow.
double product_cause_correlation(const std::string& yaml) {
  Made m = make(yaml);
  m.encoder->initialize(12);
  Rng rng(31);
  double c = 1.0, sy = 0, sc = 0, syy = 0, scc = 0, syc = 0;
  int n = 0;
  for (int t = 0; t < 20000; ++t) {
    if (rng.bernoulli(0.01)) c = -c;
    const double r = rng.bernoulli(0.5) ? 1.0 : -1.0;
    Eigen::VectorXf x(12);
    x(0) = static_cast<float>(r);
    x(1) = static_cast<float>(r * c);
    for (int i = 2; i < 12; ++i) x(i) = static_cast<float>(0.3 * rng.normal());
    const double y = m.encoder->update(x, t > 0)(0);
    if (t >= 10000) {
      sy += y, sc += c, syy += y * y, scc += c * c, syc += y * c;
      ++n;
    }
  }
  const double cov = syc / n - sy / n * sc / n;
  const double var = (syy / n - sy / n * sy / n) * (scc / n - sc / n * sc / n);
  return var > 0 ? std::abs(cov) / std::sqrt(var) : 0.0;
}

TEST(EncoderChain, TheQuadraticChainFindsAProductCause) {
  // Shows: the shipped group file configs/encoder/ccipca_quadratic_sfa.yaml (ccipca -> quadratic ->
  // batch_sfa) finds a slow sign that is the product of two fast inputs; the same chain without the
  // quadratic stage cannot (a linear slow feature has no product).
  std::ifstream f(std::string(SKILLAB_SOURCE_DIR) + "/configs/encoder/ccipca_quadratic_sfa.yaml");
  ASSERT_TRUE(f) << "configs/encoder/ccipca_quadratic_sfa.yaml";
  std::string yaml = "encoder:\n", line;
  while (std::getline(f, line)) yaml += "  " + line + "\n";
  EXPECT_GT(product_cause_correlation(yaml), 0.9);
  EXPECT_LT(product_cause_correlation(R"(
encoder:
  plugin: chain
  stages: [ccipca, batch_sfa]
  batch_sfa: {window: 0, refit_every: 500, max_whitening_dim: 10, variance_share: 0.999}
)"),
            0.3);
}

}  // namespace
}  // namespace skillab
