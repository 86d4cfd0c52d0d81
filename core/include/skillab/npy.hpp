// NPY files (NumPy's binary array format): reading and writing 2-D and 3-D float32/float64 arrays
// in C order, little endian. Anything else (other dtypes or ranks, Fortran order, big endian,
// truncated or over-long files, NaN or infinite values) is an NpyError whose message names the
// file, and for a bad value its row and position.
//
//     skillab::NpyArray x = skillab::read_npy("X.npy", {2});  // rows = x.shape[0]
//     skillab::write_npy("Y.npy", {rows, cols}, y.data());
#pragma once

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>
#include "skillab/export.hpp"

namespace skillab {

/// A malformed or unsupported NPY file. The message starts with the file name.
class SKILLAB_EXPORT NpyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class NpyDtype { Float32, Float64 };

/// An array read from an NPY file, converted to double, in C order (last index fastest).
struct SKILLAB_EXPORT NpyArray {
  std::vector<std::size_t> shape;
  std::vector<double> data;
  NpyDtype dtype = NpyDtype::Float64;  ///< the dtype stored in the file

  std::size_t rows() const { return shape.empty() ? 0 : shape[0]; }
  /// Values per row (the product of the shape after the first axis).
  std::size_t row_size() const;
  double at(std::size_t i, std::size_t j) const { return data[i * shape[1] + j]; }
  double at(std::size_t i, std::size_t j, std::size_t k) const {
    return data[(i * shape[1] + j) * shape[2] + k];
  }
};

/// Parses the bytes of an NPY file. `name` names the file in messages. `ranks` lists the accepted
/// numbers of dimensions (each 2 or 3). Throws NpyError.
SKILLAB_EXPORT NpyArray parse_npy(std::string_view bytes, const std::string& name,
                                  const std::vector<int>& ranks = {2, 3});

/// Reads an NPY file (see parse_npy). Throws NpyError, also when the file cannot be read.
SKILLAB_EXPORT NpyArray read_npy(const std::filesystem::path& path,
                                 const std::vector<int>& ranks = {2, 3});

/// The bytes of an NPY file (format version 1.0) holding `data` (C order) with `shape` (2 or 3
/// dimensions). Throws NpyError for another rank, or NaN / infinite values (naming the row).
SKILLAB_EXPORT std::string format_npy(const std::vector<std::size_t>& shape, const double* data,
                                      NpyDtype dtype = NpyDtype::Float64,
                                      const std::string& name = "<array>");

/// Writes an NPY file whole (temporary file, then rename). Throws NpyError or std::runtime_error.
SKILLAB_EXPORT void write_npy(const std::filesystem::path& path,
                              const std::vector<std::size_t>& shape, const double* data,
                              NpyDtype dtype = NpyDtype::Float64);

}  // namespace skillab
