// Params JSON: {"model": NAME, "version": 1, "params": {"body.height": 0.8, ...}} (docs/FORMATS.md).
#pragma once
#include <string>

#include "procspace/models/procedural_model.hpp"

namespace procspace {

struct NamedParams {
  std::string model;
  Params values;  // raw, in spec order
};

inline constexpr int kParamsJsonVersion = 1;

// Parses and validates: unknown model or name, NaN, out of range, wrong version -> ParamError/FormatError
// (a duplicate key or a number like 1e400 is a FormatError naming the field). `source` names it in errors.
NamedParams parse_params_json(const std::string& text, const std::string& source = "params JSON");
NamedParams read_params_json(const std::string& path);
std::string params_to_json(const ProceduralModel& model, const Params& raw);
void write_params_json(const ProceduralModel& model, const Params& raw, const std::string& path);

}  // namespace procspace
