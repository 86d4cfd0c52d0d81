// Tests of the plugin loader against one good plugin and one deliberately broken shared object per
// failure.
#include <gtest/gtest.h>

#include "skillab/encoder.hpp"
#include "skillab/loader.hpp"
#include "skillab/simulator.hpp"
#include "test_util.hpp"

using skillab::ConfigNode;
using skillab::PluginArgs;
using skillab::PluginError;
using skillab::PluginErrorKind;
using skillab::PluginLoader;

namespace {

struct Failure {
  PluginErrorKind kind;
  std::string message;
};

PluginArgs args_for(const ConfigNode& section) {
  PluginArgs a;
  a.config = &section;
  a.section = "encoder";
  return a;
}

template <class I = skillab::Encoder>
Failure fail_creating(PluginLoader& loader, const std::string& name,
                      const ConfigNode& section = {}) {
  try {
    loader.create<I>(name, args_for(section));
  } catch (const PluginError& e) {
    return {e.kind(), e.what()};
  }
  return {PluginErrorKind::NotFound, "(no error)"};
}

PluginLoader test_loader() { return PluginLoader({TEST_PLUGIN_DIR}); }

}  // namespace

// A good plugin loads, works, keeps its library alive after the loader dies, and validates its
// section.
TEST(Loader, GoodPluginWorksAndOutlivesLoader) {
  std::shared_ptr<skillab::Encoder> enc;
  {
    PluginLoader loader({TEST_PLUGIN_DIR});
    const ConfigNode section = ConfigNode::parse("gain: 2.5\n", "t.yaml");
    enc = loader.create<skillab::Encoder>("test_good", args_for(section));
  }
  enc->initialize(3);
  Eigen::VectorXf x(3);
  x << 2.0f, 0.0f, 0.0f;
  EXPECT_DOUBLE_EQ(enc->encode(x)(0), 5.0);  // the code still runs: the library is still loaded

  // Validating its section: a value out of range and an unknown key are config errors that name
  // the file, line, key and (for the typo) the key meant, raised through the loader as they are.
  PluginLoader loader = test_loader();
  const auto config_error = [&](const std::string& yaml) -> std::string {
    const ConfigNode section = ConfigNode::parse(yaml, "t.yaml");
    try {
      loader.create<skillab::Encoder>("test_good", args_for(section));
    } catch (const skillab::ConfigError& e) {
      return e.what();
    }
    return "(no error)";
  };
  const std::string range = config_error("gain: -1\n");
  EXPECT_NE(range.find("t.yaml:1:7"), std::string::npos) << range;
  EXPECT_NE(range.find("encoder.gain"), std::string::npos) << range;
  EXPECT_NE(range.find("out of range"), std::string::npos) << range;
  const std::string typo = config_error("gain: 2\ngian: 3\n");
  EXPECT_NE(typo.find("t.yaml:2:1"), std::string::npos) << typo;
  EXPECT_NE(typo.find("unknown key 'gian' in section 'encoder' (did you mean 'gain'?)"),
            std::string::npos)
      << typo;
}

// A plugin built for another ABI version is refused with both versions named.
TEST(Loader, WrongAbiVersion) {
  PluginLoader loader = test_loader();
  const Failure f = fail_creating(loader, "test_abi");
  EXPECT_EQ(f.kind, PluginErrorKind::AbiMismatch);
  EXPECT_NE(f.message.find("ABI version 999"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("skillab_encoder_test_abi.so"), std::string::npos) << f.message;
}

// A plugin built with another Eigen alignment or C++ ABI (e.g. without the core's -march) is
// refused before anything of it runs, with both build signatures in the message.
TEST(Loader, BuildMismatch) {
  PluginLoader loader = test_loader();
  const Failure f = fail_creating(loader, "test_build");
  EXPECT_EQ(f.kind, PluginErrorKind::BuildMismatch);
  EXPECT_NE(f.message.find("align 16/16, cxx11-abi 0"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find(skillab::kBuildSignature), std::string::npos) << f.message;
}

// A descriptor with the wrong magic is refused as not a skillab plugin.
TEST(Loader, BadMagic) {
  PluginLoader loader = test_loader();
  const Failure f = fail_creating(loader, "test_magic");
  EXPECT_EQ(f.kind, PluginErrorKind::BadMagic);
  EXPECT_NE(f.message.find("bad magic 0x12345678"), std::string::npos) << f.message;
}

// A descriptor whose struct size differs from ours is refused with both sizes.
TEST(Loader, BadStructSize) {
  PluginLoader loader = test_loader();
  const Failure f = fail_creating(loader, "test_size");
  EXPECT_EQ(f.kind, PluginErrorKind::BadStructSize);
  EXPECT_NE(f.message.find("struct size 12"), std::string::npos) << f.message;
}

// A shared object without the descriptor symbol is refused, naming the symbol.
TEST(Loader, NoDescriptorSymbol) {
  PluginLoader loader = test_loader();
  const Failure f = fail_creating(loader, "test_nodesc");
  EXPECT_EQ(f.kind, PluginErrorKind::NoDescriptor);
  EXPECT_NE(f.message.find("skillab_plugin_descriptor"), std::string::npos) << f.message;
}

// A plugin whose descriptor declares another kind is refused, naming both kinds.
TEST(Loader, WrongKind) {
  PluginLoader loader = test_loader();
  const Failure f = fail_creating(loader, "test_kind");
  EXPECT_EQ(f.kind, PluginErrorKind::WrongKind);
  EXPECT_NE(f.message.find("is a simulator plugin, but a encoder was requested"), std::string::npos)
      << f.message;
}

// create() returning null is its own error.
TEST(Loader, CreateReturnsNull) {
  PluginLoader loader = test_loader();
  const Failure f = fail_creating(loader, "test_null");
  EXPECT_EQ(f.kind, PluginErrorKind::CreateReturnedNull);
  EXPECT_NE(f.message.find("create() returned null"), std::string::npos) << f.message;
}

// A plugin that throws in its constructor is reported with the plugin's own message.
TEST(Loader, CreateThrows) {
  PluginLoader loader = test_loader();
  const Failure f = fail_creating(loader, "test_throws");
  EXPECT_EQ(f.kind, PluginErrorKind::CreateFailed);
  EXPECT_NE(f.message.find("deliberate failure in the constructor"), std::string::npos)
      << f.message;
}

// A plugin that rejects its config section throws a ConfigError located in the YAML, not a
// PluginError.
TEST(Loader, PluginRejectsItsConfig) {
  PluginLoader loader = test_loader();
  const ConfigNode section = ConfigNode::parse("gain: 1\ngian: 2\n", "enc.yaml");
  try {
    loader.create<skillab::Encoder>("test_good", args_for(section));
    FAIL() << "no error";
  } catch (const skillab::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("enc.yaml:2:1"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'gain'"), std::string::npos) << m;
  }
}

// A file that is not a shared object is refused with dlopen's reason.
TEST(Loader, NotASharedObject) {
  skillab::test::TempDir dir;
  const auto p = dir.write("skillab_encoder_text.so", "this is text, not ELF\n");
  PluginLoader loader({dir.path});
  const Failure f = fail_creating(loader, p.string());
  EXPECT_EQ(f.kind, PluginErrorKind::NotSharedObject);
  EXPECT_NE(f.message.find("cannot load the file as a shared object"), std::string::npos)
      << f.message;
  EXPECT_NE(f.message.find(p.string()), std::string::npos) << f.message;
}

// An explicit path that does not exist is its own error; an unknown name lists what was searched
// and found.
TEST(Loader, MissingPathAndUnknownName) {
  PluginLoader loader = test_loader();
  Failure f = fail_creating(loader, "/nonexistent/skillab_encoder_x.so");
  EXPECT_EQ(f.kind, PluginErrorKind::MissingPath);
  f = fail_creating(loader, "test_goood");
  EXPECT_EQ(f.kind, PluginErrorKind::NotFound);
  EXPECT_NE(f.message.find("did you mean 'test_good'"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("searched:"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find(TEST_PLUGIN_DIR), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("found encoder plugins:"), std::string::npos) << f.message;
}

// Scanning lists the good plugins and records every broken candidate with its reason.
TEST(Loader, ScanListsFoundAndRejected) {
  PluginLoader loader = test_loader();
  loader.scan();
  std::vector<std::string> names;
  for (const auto& f : loader.found()) names.push_back(f.name);
  EXPECT_NE(std::find(names.begin(), names.end(), "test_good"), names.end());
  EXPECT_EQ(std::find(names.begin(), names.end(), "test_abi"), names.end());
  std::string reasons;
  for (const auto& r : loader.rejected())
    reasons += r.path.filename().string() + ": " + r.reason + "\n";
  EXPECT_NE(reasons.find("skillab_encoder_test_abi.so: built for plugin ABI version 999"),
            std::string::npos)
      << reasons;
  EXPECT_NE(reasons.find("skillab_encoder_test_nodesc.so: exports no"), std::string::npos)
      << reasons;
}

// The same plugin twice is harmless; two different versions under one name are a conflict.
TEST(Loader, DuplicatesAndConflicts) {
  PluginLoader same({TEST_PLUGIN_DIR, TEST_PLUGIN_DIR});
  EXPECT_NO_THROW(same.resolve(skillab::PluginKind::Encoder, "test_good"));
  PluginLoader conflicting({TEST_PLUGIN_DIR, TEST_PLUGIN_DIR_B});
  const Failure f = fail_creating(conflicting, "test_good");
  EXPECT_EQ(f.kind, PluginErrorKind::Conflict);
  EXPECT_NE(f.message.find("version 1.0.0"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("version 2.0.0"), std::string::npos) << f.message;
  conflicting.scan();
  bool recorded = false;
  for (const auto& r : conflicting.rejected())
    recorded |= r.reason.find("conflicts with") != std::string::npos;
  EXPECT_TRUE(recorded);
}

// SKILLAB_PLUGIN_PATH comes first in the search order.
TEST(Loader, EnvironmentPathFirst) {
  ::setenv("SKILLAB_PLUGIN_PATH", "/tmp/first:/tmp/second", 1);
  PluginLoader loader({"/tmp/config"});
  ::unsetenv("SKILLAB_PLUGIN_PATH");
  ASSERT_GE(loader.search_paths().size(), 4u);
  EXPECT_EQ(loader.search_paths()[0], "/tmp/first");
  EXPECT_EQ(loader.search_paths()[1], "/tmp/second");
  EXPECT_EQ(loader.search_paths()[2], "/tmp/config");
}
