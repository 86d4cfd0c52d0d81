// The tests' shared helpers (see support.hpp).
#include "support.hpp"

#include <stdlib.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace skillab::test {

TempDir::TempDir(const std::string& prefix) {
  std::string tmpl = (fs::temp_directory_path() / (prefix + "-XXXXXX")).string();
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error("cannot create " + tmpl);
  path = tmpl;
}

TempDir::~TempDir() {
  std::error_code ec;
  if (!std::getenv("SKILLAB_KEEP_TEST_DIRS")) fs::remove_all(path, ec);
}

fs::path TempDir::write(const std::string& rel, const std::string& content) const {
  const fs::path p = path / rel;
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << content;
  return p;
}

fs::path skillab_binary() {
  std::error_code ec;
  return fs::read_symlink("/proc/self/exe", ec).parent_path() / "skillab";
}

bool grid_plugins_built() {
  const fs::path dir = skillab_binary().parent_path().parent_path() / "lib" / "skillab" / "plugins";
  for (const char* p :
       {"skillab_simulator_grid.so", "skillab_renderer_sketch.so", "skillab_roadmap_grid_trm.so",
        "skillab_encoder_incsfa.so", "skillab_clusterer_roc.so", "skillab_learner_lspi.so"})
    if (!fs::exists(dir / p)) return false;
  return true;
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::vector<std::string>> read_csv(const fs::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    rows.push_back(std::move(cells));
  }
  return rows;
}

ShellResult run_shell(const std::string& command) {
  ShellResult r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace skillab::test
