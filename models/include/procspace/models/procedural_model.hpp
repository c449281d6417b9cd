// The interface every procedural rule set implements, and the registry of models by name.
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "procspace/models/mesh.hpp"
#include "procspace/models/param_spec.hpp"

namespace procspace {

struct Preset {
  std::string name;
  std::string description;
  std::map<std::string, double> values;  // raw values; names missing take defaults
};

class ProceduralModel {
 public:
  virtual ~ProceduralModel() = default;
  virtual std::string name() const = 0;
  virtual std::string description() const = 0;
  virtual const ParamSpec& spec() const = 0;
  virtual const std::vector<Preset>& presets() const = 0;
  // Deterministic and continuous in every parameter. Throws ParamError if raw fails spec().validate().
  virtual Mesh generate(const Params& raw) const = 0;

  Params preset(const std::string& preset_name) const;  // throws ParamError for an unknown preset
  // Uniform random raw parameters from a seed (std::mt19937_64, reproducible across runs).
  Params random(uint64_t seed) const;
};

// Registered models: "containers", "trees". Throws ParamError naming the known models otherwise.
const ProceduralModel& model(const std::string& name);
std::vector<std::string> model_names();

}  // namespace procspace
