// NPY reading and writing: a strict parser of the version 1-3 header and little-endian float data.
#include "skillab/npy.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "skillab/io.hpp"

namespace skillab {

static_assert(std::endian::native == std::endian::little, "NPY code assumes a little-endian host");

std::size_t NpyArray::row_size() const {
  std::size_t n = 1;
  for (std::size_t i = 1; i < shape.size(); ++i) n *= shape[i];
  return shape.empty() ? 0 : n;
}

namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr std::size_t kMagicLen = 6;

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw NpyError(name + ": " + what);
}

std::string shape_text(const std::vector<std::size_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

std::string ranks_text(const std::vector<int>& ranks) {
  std::string s;
  for (std::size_t i = 0; i < ranks.size(); ++i) {
    if (i) s += i + 1 == ranks.size() ? " or " : ", ";
    s += std::to_string(ranks[i]) + "-D";
  }
  return s;
}

// A tiny reader for the header's Python dict literal: {'descr': '<f8', 'fortran_order': False,
// 'shape': (3, 4), }.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& name) : t_(text), name_(name) {}

  void parse(std::string& descr, bool& fortran, std::vector<std::size_t>& shape) {
    bool have_descr = false, have_fortran = false, have_shape = false;
    expect('{');
    for (;;) {
      skip();
      if (peek() == '}') {
        ++i_;
        break;
      }
      const std::string key = quoted();
      expect(':');
      if (key == "descr") {
        descr = quoted();
        have_descr = true;
      } else if (key == "fortran_order") {
        fortran = boolean();
        have_fortran = true;
      } else if (key == "shape") {
        shape = tuple();
        have_shape = true;
      } else {
        fail(name_, "unexpected key '" + key + "' in the NPY header");
      }
      skip();
      if (peek() == ',') {
        ++i_;
        continue;
      }
      expect('}');
      break;
    }
    if (!have_descr || !have_fortran || !have_shape)
      fail(name_, "the NPY header lacks one of 'descr', 'fortran_order', 'shape'");
  }

 private:
  char peek() const { return i_ < t_.size() ? t_[i_] : '\0'; }
  void skip() {
    while (i_ < t_.size() && std::isspace(static_cast<unsigned char>(t_[i_]))) ++i_;
  }
  void expect(char c) {
    skip();
    if (peek() != c) bad();
    ++i_;
  }
  [[noreturn]] void bad() const {
    fail(name_, "malformed NPY header near character " + std::to_string(i_) + ": '" +
                    std::string(t_.substr(0, 120)) + "'");
  }
  std::string quoted() {
    skip();
    const char q = peek();
    if (q != '\'' && q != '"') bad();
    const std::size_t end = t_.find(q, i_ + 1);
    if (end == std::string_view::npos) bad();
    std::string s(t_.substr(i_ + 1, end - i_ - 1));
    i_ = end + 1;
    return s;
  }
  bool boolean() {
    skip();
    if (t_.substr(i_, 4) == "True") {
      i_ += 4;
      return true;
    }
    if (t_.substr(i_, 5) == "False") {
      i_ += 5;
      return false;
    }
    bad();
  }
  std::vector<std::size_t> tuple() {
    std::vector<std::size_t> out;
    expect('(');
    for (;;) {
      skip();
      if (peek() == ')') {
        ++i_;
        return out;
      }
      if (!std::isdigit(static_cast<unsigned char>(peek()))) bad();
      std::size_t v = 0;
      while (std::isdigit(static_cast<unsigned char>(peek()))) {
        const std::size_t d = static_cast<std::size_t>(peek() - '0');
        if (v > (std::numeric_limits<std::size_t>::max() - d) / 10) bad();
        v = v * 10 + d;
        ++i_;
      }
      out.push_back(v);
      skip();
      if (peek() == ',') ++i_;
    }
  }

  std::string_view t_;
  const std::string& name_;
  std::size_t i_ = 0;
};

// "row 3, column 2" (2-D) or "row 3, index [3, 1, 2]" (3-D) for flat index `flat`.
std::string position(const std::vector<std::size_t>& shape, std::size_t flat) {
  std::vector<std::size_t> idx(shape.size());
  for (std::size_t d = shape.size(); d-- > 0;) {
    idx[d] = flat % shape[d];
    flat /= shape[d];
  }
  std::string s = "row " + std::to_string(idx[0]);
  if (shape.size() == 2) return s + ", column " + std::to_string(idx[1]);
  s += ", index [";
  for (std::size_t d = 0; d < idx.size(); ++d) s += (d ? ", " : "") + std::to_string(idx[d]);
  return s + "]";
}

void check_finite(const std::vector<std::size_t>& shape, const double* data, std::size_t n,
                  const std::string& name) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(data[i]))
      fail(name, position(shape, i) + " (counting from 0): value is " +
                     (std::isnan(data[i]) ? std::string("NaN") : std::string("infinite")));
}

std::size_t element_count(const std::vector<std::size_t>& shape, const std::string& name) {
  std::size_t n = 1;
  for (std::size_t d : shape) {
    if (d != 0 && n > std::numeric_limits<std::size_t>::max() / 8 / d)
      fail(name, "shape " + shape_text(shape) + " is too large");
    n *= d;
  }
  return n;
}

}  // namespace

NpyArray parse_npy(std::string_view bytes, const std::string& name, const std::vector<int>& ranks) {
  if (bytes.size() < kMagicLen + 4 || std::memcmp(bytes.data(), kMagic, kMagicLen) != 0)
    fail(name, bytes.size() < kMagicLen + 4 && bytes.size() >= 1 &&
                       std::memcmp(bytes.data(), kMagic, std::min(bytes.size(), kMagicLen)) == 0
                   ? "truncated NPY file (" + std::to_string(bytes.size()) + " bytes)"
                   : "not an NPY file (no \\x93NUMPY magic)");
  const auto major = static_cast<unsigned char>(bytes[6]);
  std::size_t header_len = 0, pos = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) |
                 (static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8);
    pos = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) fail(name, "truncated NPY header");
    for (int k = 0; k < 4; ++k)
      header_len |= static_cast<std::size_t>(static_cast<unsigned char>(bytes[8 + k])) << (8 * k);
    pos = 12;
  } else {
    fail(name, "unsupported NPY format version " + std::to_string(major));
  }
  if (bytes.size() < pos + header_len)
    fail(name, "truncated NPY header (needs " + std::to_string(pos + header_len) +
                   " bytes, file has " + std::to_string(bytes.size()) + ")");
  const std::string_view header = bytes.substr(pos, header_len);
  std::string descr;
  bool fortran = false;
  NpyArray a;
  HeaderParser(header, name).parse(descr, fortran, a.shape);

  std::size_t item = 0;
  if (descr == "<f8" || descr == "=f8" || descr == "f8") {
    a.dtype = NpyDtype::Float64;
    item = 8;
  } else if (descr == "<f4" || descr == "=f4" || descr == "f4") {
    a.dtype = NpyDtype::Float32;
    item = 4;
  } else {
    fail(name, "unsupported dtype '" + descr +
                   "': only little-endian float32 ('<f4') and float64 ('<f8') are read");
  }
  if (fortran)
    fail(name, "Fortran-order arrays are not supported: save in C order (numpy.ascontiguousarray)");
  const int rank = static_cast<int>(a.shape.size());
  if (std::find(ranks.begin(), ranks.end(), rank) == ranks.end())
    fail(name, "expected a " + ranks_text(ranks) + " array, got shape " + shape_text(a.shape));

  const std::size_t n = element_count(a.shape, name);
  const std::size_t data_pos = pos + header_len;
  const std::size_t have = bytes.size() - data_pos;
  if (have < n * item) {
    const std::size_t row_bytes = a.row_size() * item;
    fail(name, "truncated: shape " + shape_text(a.shape) + " needs " + std::to_string(n * item) +
                   " bytes of data, the file has " + std::to_string(have) +
                   (row_bytes ? " (complete rows: " + std::to_string(have / row_bytes) + ")" : ""));
  }
  if (have > n * item)
    fail(name, "has " + std::to_string(have - n * item) + " bytes after the data of shape " +
                   shape_text(a.shape));
  a.data.resize(n);
  const char* src = bytes.data() + data_pos;
  if (item == 8) {
    if (n > 0) std::memcpy(a.data.data(), src, n * 8);  // an empty vector's data() may be null
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      float f;
      std::memcpy(&f, src + 4 * i, 4);
      a.data[i] = f;
    }
  }
  check_finite(a.shape, a.data.data(), n, name);
  return a;
}

NpyArray read_npy(const std::filesystem::path& path, const std::vector<int>& ranks) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path.string(), "cannot open the file");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) fail(path.string(), "read error");
  return parse_npy(s.str(), path.string(), ranks);
}

std::string format_npy(const std::vector<std::size_t>& shape, const double* data, NpyDtype dtype,
                       const std::string& name) {
  if (shape.size() != 2 && shape.size() != 3)
    fail(name, "only 2-D and 3-D arrays are written, got shape " + shape_text(shape));
  const std::size_t n = element_count(shape, name);
  check_finite(shape, data, n, name);
  std::string dict = std::string("{'descr': '") + (dtype == NpyDtype::Float64 ? "<f8" : "<f4") +
                     "', 'fortran_order': False, 'shape': " + shape_text(shape) + ", }";
  // Pad with spaces so that magic + version + length + dict + '\n' is a multiple of 64.
  const std::size_t unpadded = kMagicLen + 2 + 2 + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict += '\n';
  if (dict.size() > 65535) fail(name, "NPY header too long");
  std::string out(kMagic, kMagicLen);
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(dict.size() & 0xff);
  out += static_cast<char>(dict.size() >> 8);
  out += dict;
  const std::size_t item = dtype == NpyDtype::Float64 ? 8 : 4;
  const std::size_t start = out.size();
  out.resize(start + n * item);
  if (item == 8) {
    if (n > 0) std::memcpy(out.data() + start, data, n * 8);  // `data` may be null when empty
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const float f = static_cast<float>(data[i]);
      if (!std::isfinite(f))
        fail(name, position(shape, i) + " (counting from 0): value overflows float32");
      std::memcpy(out.data() + start + 4 * i, &f, 4);
    }
  }
  return out;
}

void write_npy(const std::filesystem::path& path, const std::vector<std::size_t>& shape,
               const double* data, NpyDtype dtype) {
  write_file_atomic(path, format_npy(shape, data, dtype, path.string()));
}

}  // namespace skillab
