// NumPy .npy files of 2-D float32 arrays (version 1.0, '<f4', C order), readable with numpy.load.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace procspace {

// A rows x cols float32 matrix, row-major (C order): element (r, c) is data[r * cols + c].
struct NpyArray {
  size_t rows = 0;
  size_t cols = 0;
  std::vector<float> data;

  float& at(size_t r, size_t c) { return data[r * cols + c]; }
  float at(size_t r, size_t c) const { return data[r * cols + c]; }
  // Throws ValidationError when data.size() != rows * cols.
  void validate() const;
};

// What read_npy accepts in the data: any float, or finite values only (NaN/inf -> FormatError naming the
// cell).
enum class NpyValues { kAny, kFinite };

// Encodes as .npy bytes (header padded to 64 bytes). Throws ValidationError if the array fails validate().
std::string encode_npy(const NpyArray& array);
// Decodes .npy bytes; `what` names the source in errors. Throws FormatError for a bad magic, version, dtype,
// fortran_order, shape (must be 2-D) or data length, and for non-finite values under NpyValues::kFinite.
NpyArray decode_npy(const std::string& bytes, const std::string& what, NpyValues values = NpyValues::kAny);

// File versions: writes atomically (IoError on failure); reads throw IoError or FormatError naming the path.
void write_npy(const NpyArray& array, const std::string& path);
NpyArray read_npy(const std::string& path, NpyValues values = NpyValues::kAny);

}  // namespace procspace
