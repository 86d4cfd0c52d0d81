// File helpers: whole-file atomic writes and the binary encoding of plugin states.
#include "skillab/io.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <istream>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include <fcntl.h>
#include <unistd.h>

#include "skillab/hash.hpp"

namespace skillab {

void write_file_atomic(const std::filesystem::path& path, std::string_view content) {
  namespace fs = std::filesystem;
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  // Errors name the file being written (and its temporary name); the temporary file is removed and
  // `path`, if it exists, is left as it was.
  auto fail = [&](const std::string& what, int err, int fd) {
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot write " + path.string() + " (" + what + " " +
                             tmp.filename().string() + "): " + std::strerror(err));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("creating", errno, -1);
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("writing", errno, fd);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) fail("syncing", errno, fd);
  if (::close(fd) != 0) fail("closing", errno, -1);
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " +
                             ec.message());
  }
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

namespace {
void need(std::istream& in, const char* what) {
  if (!in) throw std::runtime_error(std::string("truncated state: could not read ") + what);
}
}  // namespace

void write_u64(std::ostream& out, std::uint64_t v) {
  unsigned char b[8];
  for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));
  out.write(reinterpret_cast<const char*>(b), 8);
}
std::uint64_t read_u64(std::istream& in) {
  unsigned char b[8];
  in.read(reinterpret_cast<char*>(b), 8);
  need(in, "an integer");
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b[i]) << (8 * i);
  return v;
}
void write_f64(std::ostream& out, double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, 8);
  write_u64(out, u);
}
double read_f64(std::istream& in) {
  const std::uint64_t u = read_u64(in);
  double v;
  std::memcpy(&v, &u, 8);
  return v;
}
void write_string(std::ostream& out, std::string_view s) {
  write_u64(out, s.size());
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}
std::string read_string(std::istream& in, std::size_t max_size) {
  const std::uint64_t n = read_u64(in);
  if (n > max_size)
    throw std::runtime_error("corrupt state: string of " + std::to_string(n) + " bytes");
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  need(in, "a string");
  return s;
}
void write_doubles(std::ostream& out, const double* data, std::size_t n) {
  write_u64(out, n);
  for (std::size_t i = 0; i < n; ++i) write_f64(out, data[i]);
}
void read_doubles(std::istream& in, double* data, std::size_t n) {
  const std::uint64_t m = read_u64(in);
  if (m != n)
    throw std::runtime_error("incompatible state: expected " + std::to_string(n) +
                             " values, found " + std::to_string(m));
  for (std::size_t i = 0; i < n; ++i) data[i] = read_f64(in);
}
std::uint64_t remaining_bytes(std::istream& in) {
  const std::streampos here = in.tellg();
  if (here < 0) return std::numeric_limits<std::uint64_t>::max();
  in.seekg(0, std::ios::end);
  const std::streampos end = in.tellg();
  in.seekg(here);
  if (end < here || !in) {
    in.clear();
    in.seekg(here);
    return std::numeric_limits<std::uint64_t>::max();
  }
  return static_cast<std::uint64_t>(end - here);
}

void write_header(std::ostream& out, std::string_view tag, std::uint64_t version) {
  write_string(out, tag);
  write_u64(out, version);
}
void read_header(std::istream& in, std::string_view tag, std::uint64_t version) {
  std::string t;
  try {
    t = read_string(in, 256);
  } catch (const std::runtime_error&) {
    throw std::runtime_error("not a " + std::string(tag) + " state (unreadable header)");
  }
  if (t != tag)
    throw std::runtime_error("not a " + std::string(tag) + " state (found '" + t + "')");
  const std::uint64_t v = read_u64(in);
  if (v != version)
    throw std::runtime_error(std::string(tag) + " state has version " + std::to_string(v) +
                             ", expected " + std::to_string(version));
}

std::string csv_field(std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string html_escape(std::string_view s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string hash_hex(std::string_view bytes) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a64(bytes)));
  return buf;
}

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace skillab
