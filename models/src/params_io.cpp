#include "procspace/models/params_io.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/json_read.hpp"

namespace procspace {

NamedParams parse_params_json(const std::string& text, const std::string& source) {
  const nlohmann::json j = parse_json(text, source);
  if (!j.is_object()) throw FormatError(fmt::format("{}: top level must be an object", source));
  if (!j.contains("model") || !j["model"].is_string())
    throw FormatError(fmt::format("{}: 'model' must be a string", source));
  if (j.contains("version") && json_integer<int64_t>(j["version"], "version", source) != kParamsJsonVersion)
    throw FormatError(fmt::format("{}: 'version' must be {}", source, kParamsJsonVersion));
  if (!j.contains("params") || !j["params"].is_object())
    throw FormatError(fmt::format("{}: 'params' must be an object", source));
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
  return parse_params_json(read_file(path), path);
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
