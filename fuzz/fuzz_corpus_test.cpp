// The fuzz corpus as a regression test: every file of fuzz/corpus/<target>/ (seeds, and the
// minimised inputs that once crashed a reader) goes through that target's LLVMFuzzerTestOneInput,
// compiled here under its own name, in the normal build. A crash or an uncaught exception fails
// the test; under SKILLAB_SANITIZE=address so does a sanitizer report.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int fuzz_entry_config(const std::uint8_t*, std::size_t);
extern "C" int fuzz_entry_npy(const std::uint8_t*, std::size_t);
extern "C" int fuzz_entry_store(const std::uint8_t*, std::size_t);
extern "C" int fuzz_entry_sweep(const std::uint8_t*, std::size_t);
extern "C" int fuzz_entry_state(const std::uint8_t*, std::size_t);
extern "C" int fuzz_entry_apply(const std::uint8_t*, std::size_t);

namespace fs = std::filesystem;

namespace {

using Entry = int (*)(const std::uint8_t*, std::size_t);

// Runs `entry` on every file of corpus/<target>/; returns how many there were.
std::size_t run_corpus(const std::string& target, Entry entry) {
  const fs::path dir = fs::path(FUZZ_CORPUS_DIR) / target;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0);
  }
  return files.size();
}

}  // namespace

// The config reader, composition, overrides and settings reader survive every config corpus file.
TEST(FuzzCorpus, Config) { EXPECT_GT(run_corpus("config", fuzz_entry_config), 0u); }

// The NPY reader survives every NPY corpus file.
TEST(FuzzCorpus, Npy) { EXPECT_GT(run_corpus("npy", fuzz_entry_npy), 0u); }

// The abstraction and skill loaders survive every store corpus file.
TEST(FuzzCorpus, Store) { EXPECT_GT(run_corpus("store", fuzz_entry_store), 0u); }

// The sweep spec reader and grid expansion survive every sweep corpus file.
TEST(FuzzCorpus, Sweep) { EXPECT_GT(run_corpus("sweep", fuzz_entry_sweep), 0u); }

// The encoder and clusterer plugins' state readers survive every state corpus file.
TEST(FuzzCorpus, State) { EXPECT_GT(run_corpus("state", fuzz_entry_state), 0u); }

// `skillab apply`'s handling of its input survives every apply corpus file.
TEST(FuzzCorpus, Apply) { EXPECT_GT(run_corpus("apply", fuzz_entry_apply), 0u); }
