// PLACEHOLDER: replaced by the real rule set.
#include "procspace/models/geometry.hpp"
#include "registry.hpp"

namespace procspace {
namespace {
class Placeholder : public ProceduralModel {
 public:
  std::string name() const override { return "trees"; }
  std::string description() const override { return "placeholder"; }
  const ParamSpec& spec() const override { return spec_; }
  const std::vector<Preset>& presets() const override { return presets_; }
  Mesh generate(const Params& raw) const override {
    spec_.validate(raw);
    Mesh m;
    const float h = static_cast<float>(raw[0]);
    add_hexahedron({Eigen::Vector3f(0, 0, 0), {0, 0, -1}, {1, 0, -1}, {1, 0, 0}},
                   {Eigen::Vector3f(0, h, 0), {0, h, -1}, {1, h, -1}, {1, h, 0}}, Part::kBody, m);
    return m;
  }
 private:
  ParamSpec spec_{{{"body.height", 0.1, 2.0, 1.0, "height"}}};
  std::vector<Preset> presets_{{"default", "default", {}}};
};
}  // namespace
std::unique_ptr<ProceduralModel> make_trees() { return std::make_unique<Placeholder>(); }
}  // namespace procspace
