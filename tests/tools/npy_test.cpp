// Tests of the NPY reader and writer against bytes written by NumPy 1.24 (np.save), and of its
// errors: other dtypes and ranks, Fortran order, truncation, trailing bytes, NaN and infinity.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "skillab/npy.hpp"

namespace {

std::string hex_bytes(const std::string& hex) {
  std::string out;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
    out += static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16));
  return out;
}

// np.save of `dict_text` padded by NumPy to `header_len` bytes (version 1.0), then the data bytes.
std::string numpy_file(const std::string& dict_text, std::size_t header_len,
                       const std::string& data_hex) {
  std::string h = dict_text;
  h.resize(header_len - 1, ' ');
  h += '\n';
  std::string out = std::string("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header_len & 0xff);
  out += static_cast<char>(header_len >> 8);
  return out + h + hex_bytes(data_hex);
}

// np.save(np.array([[1, 2, 3], [4, 5.5, -6]], dtype=np.float32))
const std::string kF32 = numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }",
                                    0x76, "0000803f0000004000004040000080400000b0400000c0c0");
// np.save(np.arange(8, dtype=np.float64).reshape(2, 2, 2) / 4)
const std::string kF64 = numpy_file(
    "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2, 2), }", 0x76,
    "0000000000000000000000000000d03f000000000000e03f000000000000e83f000000000000f03f000000000000f4"
    "3f000000000000f83f000000000000fc3f");

std::string error_of(const std::string& bytes, const std::vector<int>& ranks = {2, 3}) {
  try {
    skillab::parse_npy(bytes, "X.npy", ranks);
  } catch (const skillab::NpyError& e) {
    return e.what();
  }
  return "";
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

// NumPy's float32 2-D and float64 3-D files read back to the saved values and shapes.
TEST(Npy, ReadsNumpyFiles) {
  const auto a = skillab::parse_npy(kF32, "a.npy");
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(a.dtype, skillab::NpyDtype::Float32);
  EXPECT_EQ(a.data, (std::vector<double>{1, 2, 3, 4, 5.5, -6}));
  EXPECT_EQ(a.at(1, 2), -6.0);
  const auto b = skillab::parse_npy(kF64, "b.npy");
  EXPECT_EQ(b.shape, (std::vector<std::size_t>{2, 2, 2}));
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(b.data[i], i / 4.0);
  EXPECT_EQ(b.at(1, 0, 1), 5 / 4.0);
  EXPECT_EQ(b.row_size(), 4u);
}

// Our writer produces byte for byte what np.save writes for the same arrays.
TEST(Npy, WritesWhatNumpyWrites) {
  const std::vector<double> a = {1, 2, 3, 4, 5.5, -6};
  EXPECT_EQ(skillab::format_npy({2, 3}, a.data(), skillab::NpyDtype::Float32), kF32);
  std::vector<double> b(8);
  for (std::size_t i = 0; i < 8; ++i) b[i] = i / 4.0;
  EXPECT_EQ(skillab::format_npy({2, 2, 2}, b.data()), kF64);
}

// A version 2.0 header (4-byte length) is read too.
TEST(Npy, ReadsVersion2) {
  std::string h = "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1), }";
  h.resize(0x73, ' ');
  h += '\n';
  const std::string bytes =
      std::string("\x93NUMPY\x02\x00\x74\x00\x00\x00", 12) + h + hex_bytes("000000000000d03f");
  const auto a = skillab::parse_npy(bytes, "v2.npy");
  EXPECT_EQ(a.data, (std::vector<double>{0.25}));
}

// A write/read round trip through a file keeps every value.
TEST(Npy, FileRoundTrip) {
  const auto path = std::filesystem::temp_directory_path() / "skillab-npy-roundtrip.npy";
  std::vector<double> v(5 * 7);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::sin(static_cast<double>(i)) * 1e3;
  skillab::write_npy(path, {5, 7}, v.data());
  const auto a = skillab::read_npy(path);
  EXPECT_EQ(a.data, v);
  std::filesystem::remove(path);
}

// Unsupported files fail with a message naming the file and the reason.
TEST(Npy, ClearErrors) {
  std::string e = error_of(kF32, {3});
  EXPECT_TRUE(has(e, "X.npy") && has(e, "expected a 3-D array, got shape (2, 3)")) << e;
  std::string other = kF32;
  other.replace(other.find("<f4"), 3, "<i4");
  e = error_of(other);
  EXPECT_TRUE(has(e, "X.npy") && has(e, "unsupported dtype '<i4'")) << e;
  other = kF32;
  other.replace(other.find("<f4"), 3, ">f4");
  EXPECT_TRUE(has(error_of(other), "unsupported dtype '>f4'"));
  other = kF32;
  other.replace(other.find("False"), 5, "True ");
  EXPECT_TRUE(has(error_of(other), "Fortran-order")) << error_of(other);
  other = kF32;
  other.replace(other.find("(2, 3)"), 6, "(6,)  ");
  EXPECT_TRUE(has(error_of(other), "got shape (6,)")) << error_of(other);
  e = error_of(kF32.substr(0, kF32.size() - 3));
  EXPECT_TRUE(has(e, "X.npy") && has(e, "truncated") && has(e, "complete rows: 1")) << e;
  EXPECT_TRUE(has(error_of(kF32.substr(0, 60)), "truncated NPY header"))
      << error_of(kF32.substr(0, 60));
  EXPECT_TRUE(has(error_of(kF32 + "xx"), "2 bytes after the data")) << error_of(kF32 + "xx");
  EXPECT_TRUE(has(error_of("hello world, not numpy"), "not an NPY file"));
  EXPECT_TRUE(has(error_of(""), "not an NPY file"));
  try {
    skillab::read_npy("/nonexistent/dir/x.npy");
    FAIL();
  } catch (const skillab::NpyError& err) {
    EXPECT_TRUE(has(err.what(), "/nonexistent/dir/x.npy")) << err.what();
  }
}

// NaN and infinite values are rejected on read and write, naming the row (and column or index).
TEST(Npy, NonFiniteValues) {
  std::vector<double> v = {1, 2, 3, 4, 5, 6};
  v[4] = std::nan("");
  std::string e;
  try {
    skillab::format_npy({3, 2}, v.data(), skillab::NpyDtype::Float64, "Y.npy");
  } catch (const skillab::NpyError& err) {
    e = err.what();
  }
  EXPECT_TRUE(has(e, "Y.npy") && has(e, "row 2, column 0") && has(e, "NaN")) << e;
  // A file with +inf at [1, 0, 1] (written byte by byte, since our writer refuses it).
  std::string bytes = kF64;
  const double inf = std::numeric_limits<double>::infinity();
  std::memcpy(bytes.data() + bytes.size() - 8 * 3, &inf, 8);
  e = error_of(bytes);
  EXPECT_TRUE(has(e, "row 1, index [1, 0, 1]") && has(e, "infinite")) << e;
  // float32 overflow on write.
  v = {1e300, 0};
  EXPECT_THROW(skillab::format_npy({1, 2}, v.data(), skillab::NpyDtype::Float32),
               skillab::NpyError);
}

// An array with no rows reads and writes back (found by fuzz_npy: memcpy from a null pointer).
TEST(Npy, EmptyArrays) {
  const std::string bytes = skillab::format_npy({0, 4}, nullptr);
  const auto a = skillab::parse_npy(bytes, "empty.npy");
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{0, 4}));
  EXPECT_TRUE(a.data.empty());
}
