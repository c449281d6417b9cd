// Strict JSON reading shared by every loader (params, manifests, studies, sessions, textons): invalid JSON,
// a key given twice in one object, or a number too large for a double (1e400) is a FormatError naming the
// source and the field; integers are read range-checked. Its types are nlohmann's, so models links it PUBLIC.
#pragma once
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <utility>

namespace procspace {

// Parses `text`; `source` names it in errors (a path, "session"). Throws FormatError.
nlohmann::json parse_json(const std::string& text, const std::string& source);

[[noreturn]] void throw_not_an_integer(const nlohmann::json& value, const std::string& field,
                                       const std::string& where);
[[noreturn]] void throw_missing_field(const std::string& field, const std::string& where);
[[noreturn]] void throw_wrong_type(const std::string& field, const std::string& where,
                                   const std::string& why);
[[noreturn]] void throw_integer_out_of_range(const nlohmann::json& value, const std::string& field,
                                             const std::string& where, int64_t min, uint64_t max);

// `value` as an integer of type T. A non-integer (12.5, "3", true) or a value outside T's range (4294967297
// for an int) is a FormatError "WHERE: field 'FIELD' ...": nlohmann's get<T>() would truncate or wrap.
template <typename T>
T json_integer(const nlohmann::json& value, const std::string& field, const std::string& where) {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
  using Limits = std::numeric_limits<T>;
  if (value.is_number_unsigned()) {
    const uint64_t v = value.get<uint64_t>();
    if (std::cmp_less_equal(v, Limits::max())) return static_cast<T>(v);
  } else if (value.is_number_integer()) {
    const int64_t v = value.get<int64_t>();
    if (std::cmp_greater_equal(v, Limits::min()) && std::cmp_less_equal(v, Limits::max()))
      return static_cast<T>(v);
  } else {
    throw_not_an_integer(value, field, where);
  }
  throw_integer_out_of_range(value, field, where, static_cast<int64_t>(Limits::min()),
                             static_cast<uint64_t>(Limits::max()));
}

// j[key] as T: a missing key, a non-object j or a value of another type is a FormatError "WHERE: ..." naming
// the field; integers are read with json_integer.
template <typename T>
T json_field(const nlohmann::json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw_missing_field(key, where);
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    return json_integer<T>(j.at(key), key, where);
  } else {
    try {
      return j.at(key).get<T>();
    } catch (const nlohmann::json::exception& e) {
      throw_wrong_type(key, where, e.what());
    }
  }
}

}  // namespace procspace
