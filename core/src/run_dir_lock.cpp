// The lock a run holds on its directory (see run_dir_lock.hpp).
#include "skillab/run_dir_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace fs = std::filesystem;

namespace skillab {

namespace {

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

struct Holder {
  std::string pid;
  std::string text;  ///< "process 123 (skillab run on host h, started 2026-12-18 08:50:01)"
};

// Who holds the lock, from its file. The holder writes the file just after it takes the lock, so
// an empty file is read again for a moment.
Holder holder_of(const fs::path& file) {
  std::string pid, program, host, started;
  for (int attempt = 0; attempt < 20 && pid.empty(); ++attempt) {
    if (attempt > 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::ifstream in(file);
    std::string line;
    while (std::getline(in, line)) {
      const std::size_t space = line.find(' ');
      if (space == std::string::npos) continue;
      const std::string key = line.substr(0, space), value = line.substr(space + 1);
      if (key == "pid") pid = value;
      if (key == "program") program = value;
      if (key == "host") host = value;
      if (key == "started") started = value;
    }
  }
  if (pid.empty()) return {"", "a process that has not written its name into the lock file yet"};
  return {pid,
          "process " + pid + " (" + program + " on host " + host + ", started " + started + ")"};
}

}  // namespace

RunDirLock::RunDirLock(const fs::path& dir, const std::string& program, const RunDirNames& names)
    : file_(dir / kRunLockFile) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw RunDirError(names.out + " " + dir.string() + " exists and is not a directory");
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());
  fd_ = ::open(file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error("cannot create the lock file " + file_.string() + ": " +
                             std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err != EWOULDBLOCK)
      throw std::runtime_error("cannot lock " + file_.string() + ": " + std::strerror(err));
    const Holder h = holder_of(file_);
    throw RunDirError("output directory " + dir.string() + " is in use by another run: " + h.text +
                      " holds its lock " + file_.string() +
                      "; nothing was changed. Wait for that run to end or stop it" +
                      (h.pid.empty() ? "" : " (kill " + h.pid + ")") + ", or choose another " +
                      names.out);
  }
  std::ostringstream who;
  who << "pid " << ::getpid() << "\nprogram " << program << "\nhost " << host_name() << "\nstarted "
      << local_time_text() << "\n";
  const std::string text = who.str();
  if (::ftruncate(fd_, 0) != 0 ||
      ::pwrite(fd_, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) {
    const int err = errno;
    ::close(fd_);
    throw std::runtime_error("cannot write " + file_.string() + ": " + std::strerror(err));
  }
}

RunDirLock::~RunDirLock() {
  if (fd_ >= 0) ::close(fd_);
}

void clear_run_dir(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().filename() == kRunLockFile) continue;
    std::error_code rm;
    fs::remove_all(e.path(), rm);
    if (rm) throw std::runtime_error("cannot remove " + e.path().string() + ": " + rm.message());
  }
  if (ec) throw std::runtime_error("cannot list " + dir.string() + ": " + ec.message());
}

}  // namespace skillab
