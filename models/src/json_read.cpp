#include "procspace/models/json_read.hpp"

#include <fmt/format.h>

#include <set>
#include <vector>

#include "procspace/models/error.hpp"

namespace procspace {

nlohmann::json parse_json(const std::string& text, const std::string& source) {
  using Event = nlohmann::json::parse_event_t;
  std::vector<std::set<std::string>> keys;  // one set per object being parsed
  std::string last_key;
  const nlohmann::json::parser_callback_t check = [&](int, Event event, nlohmann::json& parsed) {
    if (event == Event::object_start) {
      keys.emplace_back();
    } else if (event == Event::object_end) {
      if (!keys.empty()) keys.pop_back();
    } else if (event == Event::key) {
      last_key = parsed.get<std::string>();
      if (!keys.empty() && !keys.back().insert(last_key).second)
        throw FormatError(fmt::format("{}: field '{}' is given twice in one object", source, last_key));
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, check);
  } catch (const nlohmann::json::out_of_range& e) {  // 406: a number that overflows a double
    throw FormatError(fmt::format("{}: field '{}' holds a number too large for a double ({})", source,
                                  last_key.empty() ? std::string("(top level)") : last_key, e.what()));
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(fmt::format("{}: not valid JSON ({})", source, e.what()));
  }
}

void throw_not_an_integer(const nlohmann::json& value, const std::string& field, const std::string& where) {
  throw FormatError(fmt::format("{}: field '{}' must be an integer, not {}", where, field, value.dump()));
}

void throw_missing_field(const std::string& field, const std::string& where) {
  throw FormatError(fmt::format("{}: missing field '{}'", where, field));
}

void throw_wrong_type(const std::string& field, const std::string& where, const std::string& why) {
  throw FormatError(fmt::format("{}: field '{}' has the wrong type ({})", where, field, why));
}

void throw_integer_out_of_range(const nlohmann::json& value, const std::string& field,
                                const std::string& where, int64_t min, uint64_t max) {
  throw FormatError(
      fmt::format("{}: field '{}' = {} is outside [{}, {}]", where, field, value.dump(), min, max));
}

}  // namespace procspace
