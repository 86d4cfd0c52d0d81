// The checkpoint reader (`skillab run --resume`) refuses every truncation and every altered byte of
// a checkpoint file, a file written under another config and a missing one, each with a message
// naming the file and what is wrong, and leaves the file as it was. The well-formed envelope is
// built here from the documented format (header, config hash, state, state hash).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "skillab/io.hpp"
#include "skillab/pipeline/experiment.hpp"
#include "support.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kConfig = "seed: 0\nname: t\n";

std::string envelope(const std::string& config, const std::string& payload) {
  std::ostringstream f;
  skillab::write_header(f, "skillab-checkpoint", 1);
  skillab::write_string(f, skillab::hash_hex(config));
  skillab::write_string(f, payload);
  skillab::write_string(f, skillab::hash_hex(payload));
  return f.str();
}

void put(const fs::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
}

std::string error_of(const fs::path& dir, const std::string& config) {
  try {
    skillab::check_resumable(dir, config);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Checkpoint, AWellFormedEnvelopeIsAccepted) {
  skillab::test::TempDir tmp("skillab-checkpoint-test");
  put(tmp.path / "checkpoint.bin", envelope(kConfig, std::string(64, '\1')));
  EXPECT_EQ(error_of(tmp.path, kConfig), "");
}

TEST(Checkpoint, EveryTruncationAndEveryFlippedByteIsRefused) {
  skillab::test::TempDir tmp("skillab-checkpoint-test");
  const fs::path file = tmp.path / "checkpoint.bin";
  const std::string good = envelope(kConfig, std::string(40, '\7'));
  for (std::size_t n = 0; n < good.size(); ++n) {
    put(file, good.substr(0, n));
    const std::string e = error_of(tmp.path, kConfig);
    EXPECT_NE(e.find(file.string() + ": corrupt or truncated checkpoint"), std::string::npos)
        << n << " bytes: " << e;
    EXPECT_EQ(skillab::read_file(file), good.substr(0, n)) << "the reader changed the file";
  }
  for (std::size_t i = 0; i < good.size(); ++i) {
    std::string bad = good;
    bad[i] = static_cast<char>(bad[i] ^ 0x01);
    put(file, bad);
    const std::string e = error_of(tmp.path, kConfig);
    EXPECT_NE(e.find("corrupt or truncated checkpoint"), std::string::npos) << "byte " << i << e;
    EXPECT_NE(e.find("nothing was changed"), std::string::npos) << e;
  }
}

TEST(Checkpoint, AnotherConfigOrNoFileIsRefused) {
  skillab::test::TempDir tmp("skillab-checkpoint-test");
  EXPECT_NE(error_of(tmp.path, kConfig).find("holds no checkpoint"), std::string::npos);
  EXPECT_NE(error_of(tmp.path, kConfig).find("--overwrite"), std::string::npos);
  put(tmp.path / "checkpoint.bin", envelope(kConfig, "state"));
  EXPECT_NE(error_of(tmp.path, "seed: 1\nname: t\n").find("written under another config"),
            std::string::npos);
}
