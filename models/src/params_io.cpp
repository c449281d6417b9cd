#include "procspace/models/params_io.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"

namespace procspace {

NamedParams parse_params_json(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw FormatError(fmt::format("params JSON is not valid JSON: {}", e.what()));
  }
  if (!j.is_object()) throw FormatError("params JSON: top level must be an object");
  if (!j.contains("model") || !j["model"].is_string())
    throw FormatError("params JSON: 'model' must be a string");
  if (j.contains("version") &&
      (!j["version"].is_number_integer() || j["version"].get<int>() != kParamsJsonVersion))
    throw FormatError(fmt::format("params JSON: 'version' must be {}", kParamsJsonVersion));
  if (!j.contains("params") || !j["params"].is_object())
    throw FormatError("params JSON: 'params' must be an object");
  NamedParams out;
  out.model = j["model"].get<std::string>();
  const ProceduralModel& m = model(out.model);
  std::map<std::string, double> values;
  for (const auto& [name, value] : j["params"].items()) {
    // JSON has no NaN; null is what many writers emit for it.
    if (!value.is_number()) throw ParamError(fmt::format("parameter '{}' is not a number", name));
    values[name] = value.get<double>();
  }
  out.values = m.spec().from_map(values);
  return out;
}

NamedParams read_params_json(const std::string& path) {
  return parse_params_json(read_file(path));
}

std::string params_to_json(const ProceduralModel& model, const Params& raw) {
  model.spec().validate(raw);
  nlohmann::ordered_json j;
  j["model"] = model.name();
  j["version"] = kParamsJsonVersion;
  j["spec_hash"] = model.spec().hash();
  nlohmann::ordered_json params = nlohmann::ordered_json::object();
  for (size_t i = 0; i < raw.size(); ++i) params[model.spec()[i].name] = raw[i];
  j["params"] = params;
  return j.dump(2) + "\n";
}

void write_params_json(const ProceduralModel& model, const Params& raw, const std::string& path) {
  write_file_atomically(path, params_to_json(model, raw));
}

}  // namespace procspace
