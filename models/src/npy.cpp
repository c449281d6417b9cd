#include "procspace/models/npy.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <optional>
#include <string_view>
#include <variant>

#include "little_endian.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"

namespace procspace {
namespace {

constexpr std::string_view kMagic = "\x93NUMPY";
constexpr size_t kAlignment = 64;  // numpy pads the header so the data starts 64-byte aligned

using HeaderValue = std::variant<std::string, bool, std::vector<uint64_t>>;

// Parses the Python dict literal of a .npy header: string keys; string, True/False or int-tuple values.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& what) : text_(text), what_(what) {}

  std::map<std::string, HeaderValue> parse() {
    std::map<std::string, HeaderValue> out;
    expect('{');
    while (true) {
      skip_space();
      if (peek() == '}') break;
      const std::string key = parse_string();
      expect(':');
      skip_space();
      HeaderValue value = parse_value(key);
      if (!out.emplace(key, std::move(value)).second) fail(fmt::format("key '{}' appears twice", key));
      skip_space();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() != '}') fail("expected ',' or '}'");
    }
    ++pos_;
    for (; pos_ < text_.size(); ++pos_)
      if (!std::isspace(static_cast<unsigned char>(text_[pos_]))) fail("text after the closing '}'");
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const {
    throw FormatError(fmt::format("{}: npy header: {} at offset {}", what_, why, pos_));
  }
  char peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }
  void skip_space() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  void expect(char c) {
    skip_space();
    if (peek() != c) fail(fmt::format("expected '{}'", c));
    ++pos_;
  }
  std::string parse_string() {
    const char quote = peek();
    if (quote != '\'' && quote != '"') fail("expected a quoted string");
    const size_t end = text_.find(quote, pos_ + 1);
    if (end == std::string_view::npos) fail("unterminated string");
    std::string s(text_.substr(pos_ + 1, end - pos_ - 1));
    pos_ = end + 1;
    return s;
  }
  HeaderValue parse_value(const std::string& key) {
    if (peek() == '\'' || peek() == '"') return parse_string();
    if (text_.substr(pos_, 4) == "True") {
      pos_ += 4;
      return true;
    }
    if (text_.substr(pos_, 5) == "False") {
      pos_ += 5;
      return false;
    }
    if (peek() != '(') fail(fmt::format("value of '{}' is not a string, bool or tuple", key));
    ++pos_;
    std::vector<uint64_t> dims;
    while (true) {
      skip_space();
      if (peek() == ')') break;
      if (!std::isdigit(static_cast<unsigned char>(peek())))
        fail(fmt::format("'{}' holds a non-integer", key));
      uint64_t d = 0;
      while (std::isdigit(static_cast<unsigned char>(peek()))) {
        const uint64_t digit = static_cast<uint64_t>(text_[pos_++] - '0');
        if (d > (UINT64_MAX - digit) / 10) fail(fmt::format("'{}' dimension overflows", key));
        d = d * 10 + digit;
      }
      dims.push_back(d);
      skip_space();
      if (peek() == ',')
        ++pos_;
      else if (peek() != ')')
        fail(fmt::format("expected ',' or ')' in '{}'", key));
    }
    ++pos_;
    return dims;
  }

  std::string_view text_;
  const std::string& what_;
  size_t pos_ = 0;
};

template <typename T>
const T& header_field(const std::map<std::string, HeaderValue>& h, const std::string& key, const char* type,
                      const std::string& what) {
  const auto it = h.find(key);
  if (it == h.end()) throw FormatError(fmt::format("{}: npy header has no '{}'", what, key));
  const T* value = std::get_if<T>(&it->second);
  if (!value) throw FormatError(fmt::format("{}: npy header '{}' must be {}", what, key, type));
  return *value;
}

}  // namespace

void NpyArray::validate() const {
  if (cols != 0 && rows > data.size() / cols)
    throw ValidationError(fmt::format("npy array {} x {} holds only {} values", rows, cols, data.size()));
  if (data.size() != rows * cols)
    throw ValidationError(fmt::format("npy array {} x {} holds {} values", rows, cols, data.size()));
}

std::string encode_npy(const NpyArray& array) {
  array.validate();
  std::string dict =
      fmt::format("{{'descr': '<f4', 'fortran_order': False, 'shape': ({}, {}), }}", array.rows, array.cols);
  // magic (6) + version (2) + length (2) + dict + padding + '\n' is a multiple of kAlignment.
  const size_t unpadded = kMagic.size() + 4 + dict.size() + 1;
  dict.append((kAlignment - unpadded % kAlignment) % kAlignment, ' ');
  dict += '\n';
  std::string out(kMagic);
  out += '\x01';
  out += '\x00';
  put_le<uint16_t>(out, static_cast<uint16_t>(dict.size()));
  out += dict;
  out.reserve(out.size() + array.data.size() * sizeof(float));
  for (float x : array.data) put_le<float>(out, x);
  return out;
}

NpyArray decode_npy(const std::string& bytes, const std::string& what, NpyValues values) {
  if (bytes.size() < kMagic.size() + 2 || bytes.compare(0, kMagic.size(), kMagic) != 0)
    throw FormatError(fmt::format("{}: not a .npy file (bad magic)", what));
  const int major = static_cast<unsigned char>(bytes[6]), minor = static_cast<unsigned char>(bytes[7]);
  if (major < 1 || major > 3 || minor != 0)
    throw FormatError(fmt::format("{}: npy version {}.{} unsupported (1.0, 2.0 or 3.0)", what, major, minor));
  const size_t length_size = major == 1 ? 2 : 4;
  const size_t header_start = 8 + length_size;
  if (bytes.size() < header_start)
    throw FormatError(fmt::format("{}: npy file truncated in its header", what));
  const size_t header_len = major == 1 ? get_le<uint16_t>(bytes.data() + 8)
                                       : static_cast<size_t>(get_le<uint32_t>(bytes.data() + 8));
  if (bytes.size() - header_start < header_len)
    throw FormatError(fmt::format("{}: npy header says {} bytes but the file ends first", what, header_len));
  const std::string_view header(bytes.data() + header_start, header_len);
  if (header.empty() || header.back() != '\n')
    throw FormatError(fmt::format("{}: npy header does not end in a newline", what));

  const auto h = HeaderParser(header, what).parse();
  if (h.size() != 3)
    throw FormatError(fmt::format("{}: npy header must hold exactly descr, fortran_order and shape", what));
  const std::string& descr = header_field<std::string>(h, "descr", "a string", what);
  if (descr != "<f4")
    throw FormatError(fmt::format("{}: npy dtype '{}' unsupported (need '<f4')", what, descr));
  if (header_field<bool>(h, "fortran_order", "True or False", what))
    throw FormatError(fmt::format("{}: npy fortran_order True unsupported (need C order)", what));
  const auto& shape = header_field<std::vector<uint64_t>>(h, "shape", "a tuple", what);
  if (shape.size() != 2)
    throw FormatError(fmt::format("{}: npy shape has {} dimensions, need 2", what, shape.size()));

  NpyArray out;
  out.rows = shape[0];
  out.cols = shape[1];
  const size_t data_start = header_start + header_len;
  const size_t available = (bytes.size() - data_start) / sizeof(float);
  if ((out.cols != 0 && out.rows > available / out.cols) || out.rows * out.cols != available ||
      (bytes.size() - data_start) % sizeof(float) != 0)
    throw FormatError(fmt::format("{}: npy shape ({}, {}) needs {} x {} x 4 data bytes, file has {}", what,
                                  out.rows, out.cols, out.rows, out.cols, bytes.size() - data_start));
  out.data.resize(available);
  const char* p = bytes.data() + data_start;
  for (size_t i = 0; i < available; ++i) {
    out.data[i] = get_le<float>(p + i * sizeof(float));
    if (values == NpyValues::kFinite && !std::isfinite(out.data[i]))
      throw FormatError(
          fmt::format("{}: npy value at row {} column {} is not finite", what, i / out.cols, i % out.cols));
  }
  return out;
}

void write_npy(const NpyArray& array, const std::string& path) {
  write_file_atomically(path, encode_npy(array));
}

NpyArray read_npy(const std::string& path, NpyValues values) {
  return decode_npy(read_file(path), fmt::format("'{}'", path), values);
}

}  // namespace procspace
