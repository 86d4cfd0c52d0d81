// Fuzz target: the NPY reader (parse_npy), which reads user-supplied arrays (`skillab apply`,
// encoder inputs). A malformed file must be an NpyError, never a crash or an over-read.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_support.hpp"
#include "skillab/npy.hpp"

extern "C" int FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  for (const auto& ranks : {std::vector<int>{2, 3}, std::vector<int>{2}}) {
    try {
      const skillab::NpyArray a = skillab::parse_npy(bytes, "fuzz.npy", ranks);
      // What a caller does with the result: index it and write it back.
      if (a.rows() > 0 && a.row_size() > 0) (void)a.data.at(a.rows() * a.row_size() - 1);
      (void)skillab::format_npy(a.shape, a.data.data(), a.dtype, "fuzz.npy");
    } catch (const skillab::NpyError&) {
    }
  }
  return 0;
}
