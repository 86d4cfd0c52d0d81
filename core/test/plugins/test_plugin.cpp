// A tiny encoder plugin compiled several times with different flags, each build broken in one way,
// to test every failure the loader reports. The good build (no flags) is a working "scale" encoder:
// y = gain * x[0].
#include <istream>
#include <ostream>
#include <stdexcept>

#include "skillab/encoder.hpp"
#include "skillab/io.hpp"

namespace {

class ScaleEncoder final : public skillab::Encoder {
 public:
  explicit ScaleEncoder(const skillab::PluginArgs& args) {
    skillab::ConfigReader r(args.config, args.section);
    gain_ = r.number("gain", 1.0, skillab::Bounds::positive());
    r.finish();
#ifdef TEST_PLUGIN_CREATE_THROWS
    throw std::runtime_error("deliberate failure in the constructor");
#endif
  }
  void initialize(int input_dim) override { dim_ = input_dim; }
  int input_dim() const override { return dim_; }
  int output_dim() const override { return 1; }
  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool) override {
    return encode(x);
  }
  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const override {
    return Eigen::VectorXd::Constant(1, gain_ * x(0));
  }
  double progress() const override { return 0.0; }
  void save(std::ostream& out) const override {
    skillab::write_header(out, "scale", 1);
    skillab::write_f64(out, gain_);
  }
  void load(std::istream& in) override {
    skillab::read_header(in, "scale", 1);
    gain_ = skillab::read_f64(in);
  }

 private:
  double gain_ = 1.0;
  int dim_ = 0;
};

}  // namespace

#ifndef TEST_PLUGIN_NAME
#define TEST_PLUGIN_NAME "test_good"
#endif

#if defined(TEST_PLUGIN_NO_DESCRIPTOR)
// Exports nothing the loader looks for.
extern "C" __attribute__((visibility("default"))) int some_other_symbol() { return 1; }
#elif defined(TEST_PLUGIN_CREATE_NULL)
extern "C" __attribute__((visibility("default"))) const skillab_plugin*
skillab_plugin_descriptor() {
  static const skillab_plugin d{skillab::kPluginMagic,
                                sizeof(skillab_plugin),
                                skillab::kPluginAbiVersion,
                                static_cast<std::uint32_t>(skillab::PluginKind::Encoder),
                                TEST_PLUGIN_NAME,
                                "1.0.0",
                                [](const skillab::PluginArgs*) -> void* { return nullptr; },
                                [](void*) {},
                                skillab::kBuildSignature};
  return &d;
}
#elif defined(TEST_PLUGIN_MAGIC) || defined(TEST_PLUGIN_SIZE) || defined(TEST_PLUGIN_ABI) || \
    defined(TEST_PLUGIN_KIND) || defined(TEST_PLUGIN_BUILD)
#ifndef TEST_PLUGIN_MAGIC
#define TEST_PLUGIN_MAGIC skillab::kPluginMagic
#endif
#ifndef TEST_PLUGIN_SIZE
#define TEST_PLUGIN_SIZE sizeof(skillab_plugin)
#endif
#ifndef TEST_PLUGIN_ABI
#define TEST_PLUGIN_ABI skillab::kPluginAbiVersion
#endif
#ifndef TEST_PLUGIN_KIND
#define TEST_PLUGIN_KIND skillab::PluginKind::Encoder
#endif
#ifndef TEST_PLUGIN_BUILD
#define TEST_PLUGIN_BUILD skillab::kBuildSignature
#endif
extern "C" __attribute__((visibility("default"))) const skillab_plugin*
skillab_plugin_descriptor() {
  static const skillab_plugin d{TEST_PLUGIN_MAGIC,
                                static_cast<std::uint32_t>(TEST_PLUGIN_SIZE),
                                TEST_PLUGIN_ABI,
                                static_cast<std::uint32_t>(TEST_PLUGIN_KIND),
                                TEST_PLUGIN_NAME,
                                "1.0.0",
                                [](const skillab::PluginArgs* a) -> void* {
                                  skillab::Encoder* p = new ScaleEncoder(*a);
                                  return p;
                                },
                                [](void* p) { delete static_cast<skillab::Encoder*>(p); },
                                TEST_PLUGIN_BUILD};
  return &d;
}
#else
#ifndef TEST_PLUGIN_VERSION
#define TEST_PLUGIN_VERSION "1.0.0"
#endif
SKILLAB_PLUGIN(skillab::Encoder, TEST_PLUGIN_NAME, TEST_PLUGIN_VERSION, ScaleEncoder)
#endif
