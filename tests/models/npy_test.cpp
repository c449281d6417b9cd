#include "procspace/models/npy.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"

namespace fs = std::filesystem;

namespace procspace {
namespace {

NpyArray sample(size_t rows, size_t cols) {
  NpyArray a{rows, cols, std::vector<float>(rows * cols)};
  for (size_t i = 0; i < a.data.size(); ++i) a.data[i] = 0.25f * static_cast<float>(i) - 3.0f;
  return a;
}

// A .npy file with the given header dict (padded like numpy does) followed by `data_bytes` bytes.
std::string npy_with_header(const std::string& dict, size_t data_bytes, int major = 1) {
  std::string header = dict;
  const size_t prefix = major == 1 ? 10 : 12;
  while ((prefix + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += static_cast<char>(major);
  out += '\0';
  const uint32_t len = static_cast<uint32_t>(header.size());
  for (size_t k = 0; k < (major == 1 ? 2u : 4u); ++k) out += static_cast<char>((len >> (8 * k)) & 0xff);
  return out + header + std::string(data_bytes, '\0');
}

void expect_format_error(const std::string& bytes, const std::string& needle) {
  try {
    decode_npy(bytes, "test.npy");
    ADD_FAILURE() << "no error, expected '" << needle << "'";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("test.npy"), std::string::npos) << e.what();
  }
}

TEST(Npy, HeaderIsWhatNumpyWrites) {
  const std::string bytes = encode_npy(sample(3, 2));
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const size_t header_len = static_cast<unsigned char>(bytes[8]) | static_cast<unsigned char>(bytes[9]) << 8;
  EXPECT_EQ((10 + header_len) % 64, 0u);
  const std::string header = bytes.substr(10, header_len);
  EXPECT_EQ(header.rfind("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }", 0), 0u) << header;
  EXPECT_EQ(header.back(), '\n');
  ASSERT_EQ(bytes.size(), 10 + header_len + 6 * 4);
  float first = 0.0f;
  std::memcpy(&first, bytes.data() + 10 + header_len, 4);  // little-endian host
  EXPECT_EQ(first, -3.0f);
}

TEST(Npy, RoundTripsThroughAFile) {
  const std::string path =
      (fs::temp_directory_path() / ("procspace-npy-" + std::to_string(getpid()) + ".npy")).string();
  for (const auto& [rows, cols] : {std::pair<size_t, size_t>{4, 7}, {1, 1}, {0, 5}, {300, 72}}) {
    NpyArray a = sample(rows, cols);
    if (!a.data.empty()) a.data.back() = std::nanf("");
    write_npy(a, path);
    const NpyArray b = read_npy(path);
    EXPECT_EQ(b.rows, rows);
    EXPECT_EQ(b.cols, cols);
    ASSERT_EQ(b.data.size(), a.data.size());
    for (size_t i = 0; i + 1 < a.data.size(); ++i) EXPECT_EQ(b.data[i], a.data[i]);
    if (!a.data.empty()) {
      EXPECT_TRUE(std::isnan(b.data.back()));
    }
  }
  fs::remove(path);
}

TEST(Npy, AtAddressesRowMajor) {
  NpyArray a = sample(2, 3);
  EXPECT_EQ(a.at(1, 0), a.data[3]);
  a.at(0, 2) = 42.0f;
  EXPECT_EQ(a.data[2], 42.0f);
}

TEST(Npy, RejectsNonFiniteWhenAsked) {
  NpyArray a = sample(3, 4);
  a.at(2, 1) = INFINITY;
  const std::string bytes = encode_npy(a);
  EXPECT_NO_THROW(decode_npy(bytes, "x.npy"));
  try {
    decode_npy(bytes, "x.npy", NpyValues::kFinite);
    ADD_FAILURE() << "accepted an infinity";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("row 2 column 1"), std::string::npos) << e.what();
  }
}

TEST(Npy, WriterValidatesShape) {
  NpyArray a = sample(2, 2);
  a.data.pop_back();
  EXPECT_THROW(encode_npy(a), ValidationError);
}

TEST(Npy, ReadsNumpyVariants) {
  // Key order, spacing and a version 2.0 header are all things numpy may produce.
  const NpyArray a = decode_npy(
      npy_with_header("{'shape': (2, 1), 'fortran_order': False, 'descr': '<f4'}", 8, 2), "v2.npy");
  EXPECT_EQ(a.rows, 2u);
  EXPECT_EQ(a.cols, 1u);
  EXPECT_EQ(a.data, (std::vector<float>{0.0f, 0.0f}));
}

TEST(Npy, DamagedHeadersGiveFormatError) {
  const std::string ok = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }";
  EXPECT_NO_THROW(decode_npy(npy_with_header(ok, 24), "ok.npy"));
  expect_format_error("", "bad magic");
  expect_format_error("\x93NUMPX\x01\x00", "bad magic");
  expect_format_error(npy_with_header(ok, 24, 4), "version 4.0");
  expect_format_error(npy_with_header("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }", 48),
                      "'<f8'");
  expect_format_error(npy_with_header("{'descr': '>f4', 'fortran_order': False, 'shape': (2, 3), }", 24),
                      "'>f4'");
  expect_format_error(npy_with_header("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 3), }", 24),
                      "fortran_order");
  expect_format_error(npy_with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (6,), }", 24),
                      "1 dimensions");
  expect_format_error(npy_with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (1, 2, 3), }", 24),
                      "3 dimensions");
  expect_format_error(npy_with_header("{'descr': '<f4', 'shape': (2, 3), }", 24), "exactly descr");
  expect_format_error(npy_with_header("{'descr': '<f4', 'fortran_order': 0, 'shape': (2, 3), }", 24),
                      "not a string, bool or tuple");
  expect_format_error(npy_with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (2, -3), }", 24),
                      "non-integer");
  expect_format_error(npy_with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), ", 24),
                      "expected");
  expect_format_error(npy_with_header(ok, 20), "needs");
  expect_format_error(npy_with_header(ok, 28), "needs");
  expect_format_error(
      npy_with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (4611686018427387904, 4), }", 24),
      "needs");
}

TEST(Npy, TruncatedFilesGiveFormatError) {
  const std::string bytes = encode_npy(sample(5, 3));
  for (size_t length = 0; length < bytes.size(); ++length) {
    EXPECT_THROW(decode_npy(bytes.substr(0, length), "cut.npy"), FormatError) << "length " << length;
  }
  EXPECT_THROW(read_npy("/nonexistent/procspace.npy"), IoError);
}

}  // namespace
}  // namespace procspace
