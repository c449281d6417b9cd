#include "procspace/models/procedural_model.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <random>

#include "procspace/models/error.hpp"
#include "registry.hpp"

namespace procspace {

Params ProceduralModel::preset(const std::string& preset_name) const {
  for (const Preset& p : presets())
    if (p.name == preset_name) return spec().from_map(p.values);
  std::vector<std::string> names;
  for (const Preset& p : presets()) names.push_back(p.name);
  throw ParamError(fmt::format("unknown preset '{}' for model '{}' (known: {})", preset_name, name(),
                               fmt::join(names, ", ")));
}

Params ProceduralModel::random(uint64_t seed) const {
  std::mt19937_64 rng(seed);
  std::vector<double> unit(spec().size());
  for (double& u : unit)
    u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // portable, unlike std::uniform_real
  return spec().denormalize(unit);
}

namespace {

const std::vector<std::unique_ptr<ProceduralModel>>& registry() {
  static const auto models = [] {
    std::vector<std::unique_ptr<ProceduralModel>> m;
    m.push_back(make_containers());
    m.push_back(make_trees());
    return m;
  }();
  return models;
}

}  // namespace

const ProceduralModel& model(const std::string& name) {
  for (const auto& m : registry())
    if (m->name() == name) return *m;
  throw ParamError(fmt::format("unknown model '{}' (known: {})", name, fmt::join(model_names(), ", ")));
}

std::vector<std::string> model_names() {
  std::vector<std::string> names;
  for (const auto& m : registry()) names.push_back(m->name());
  return names;
}

}  // namespace procspace
