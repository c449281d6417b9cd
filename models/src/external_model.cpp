#include "procspace/models/external_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/lru_cache.hpp"

namespace procspace {
namespace {

constexpr ParamPrior::Kind kPriorKinds[] = {ParamPrior::Kind::kUniform, ParamPrior::Kind::kLogUniform,
                                            ParamPrior::Kind::kCount};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

ParamPrior prior_from_json(const nlohmann::json& j, const std::string& path, const std::string& source) {
  JsonFields f(j, path, source);
  ParamPrior prior;
  const std::string kind = f.text("kind", "uniform");
  const auto* it = std::find_if(std::begin(kPriorKinds), std::end(kPriorKinds),
                                [&](ParamPrior::Kind k) { return kind == prior_kind_name(k); });
  if (it == std::end(kPriorKinds))
    f.fail("kind", fmt::format("unknown prior kind '{}' (known: uniform, log-uniform, count)", kind));
  prior.kind = *it;
  prior.lo = f.number("lo", kNaN), prior.hi = f.number("hi", kNaN);
  prior.snap = f.number("snap", prior.snap);
  if (f.has("absent")) {
    JsonFields a(f.at("absent"), f.name("absent"), source);
    prior.absent = a.number("probability");
    prior.absent_value = a.number("value", kNaN);
    a.no_unknown_keys();
  }
  prior.needs = f.text("needs", "");
  f.no_unknown_keys();
  return prior;
}

// Whether a name can be a model name: lower-case letters, digits, '_' and '-', starting with a letter.
bool valid_model_name(const std::string& name) {
  return !name.empty() && name[0] >= 'a' && name[0] <= 'z' &&
         std::all_of(name.begin(), name.end(), [](char c) {
           return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
         });
}

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

GeneratorOptions generator_from_json(const nlohmann::json& j, const std::string& path,
                                     const std::string& source, const std::string& dir) {
  JsonFields f(j, path, source);
  GeneratorOptions g;
  const nlohmann::json& command = f.array("command");
  if (command.empty()) f.fail("command", "is empty");
  for (size_t i = 0; i < command.size(); ++i) {
    if (!command[i].is_string())
      f.fail(fmt::format("command[{}]", i), fmt::format("must be a string, not {}", command[i].dump()));
    g.command.push_back(replace_all(command[i].get<std::string>(), "{dir}", dir));
  }
  const std::string protocol = f.text("protocol");
  if (protocol != kGeneratorProtocol)
    f.fail("protocol", fmt::format("'{}' is not a known protocol (known: {})", protocol, kGeneratorProtocol));
  g.processes = f.integer<int>("processes", 1);
  if (g.processes < 1 || g.processes > 64)
    f.fail("processes", fmt::format("{} is not in [1, 64]", g.processes));
  g.timeout_s = f.number("timeout_s", g.timeout_s);
  if (!(g.timeout_s > 0.0)) f.fail("timeout_s", fmt::format("{} is not positive", g.timeout_s));
  g.startup_timeout_s = f.number("startup_timeout_s", g.startup_timeout_s);
  if (!(g.startup_timeout_s > 0.0))
    f.fail("startup_timeout_s", fmt::format("{} is not positive", g.startup_timeout_s));
  f.no_unknown_keys();
  return g;
}

class ExternalModel final : public ProceduralModel {
 public:
  explicit ExternalModel(ModelDefinition d)
      : definition_(std::move(d)), spec_(definition_.params), pool_(definition_.generator) {}
  std::string name() const override { return definition_.name; }
  std::string description() const override { return definition_.description; }
  const ParamSpec& spec() const override { return spec_; }
  const std::vector<Preset>& presets() const override { return definition_.presets; }
  const DesignPrior& design_prior() const override { return definition_.design_prior; }
  bool frontal() const override { return definition_.frontal; }
  Mesh generate(const Params& raw) const override {
    spec_.validate(raw);
    if (std::optional<Mesh> hit = cache_.find(raw)) return *std::move(hit);
    Mesh mesh = pool_.generate(raw);
    cache_.add(raw, mesh);
    return mesh;
  }

 private:
  ModelDefinition definition_;
  ParamSpec spec_;
  mutable GeneratorPool pool_;
  // The last meshes by params: a sheet and its pipeline repeat shapes (trees of ~100k triangles: ~5 MB each).
  mutable LruCache<Params, Mesh> cache_{8};
};

}  // namespace

nlohmann::ordered_json param_to_json(const Param& p) {
  nlohmann::ordered_json prior = {
      {"kind", prior_kind_name(p.prior.kind)}, {"lo", p.prior_lo()}, {"hi", p.prior_hi()}};
  if (p.prior.kind == ParamPrior::Kind::kCount) prior["snap"] = p.prior.snap;
  if (p.prior.absent > 0.0) prior["absent"] = {{"probability", p.prior.absent}, {"value", p.absent_value()}};
  if (!p.prior.needs.empty()) prior["needs"] = p.prior.needs;
  return {{"name", p.name},
          {"min", p.min},
          {"max", p.max},
          {"default", p.default_value},
          {"description", p.description},
          {"prior", prior}};
}

Param param_from_json(const nlohmann::json& j, const std::string& path, const std::string& source) {
  JsonFields f(j, path, source);
  Param p;
  p.name = f.text("name");
  p.min = f.number("min");
  p.max = f.number("max");
  p.default_value = f.number("default");
  p.description = f.text("description", "");
  if (f.has("prior")) p.prior = prior_from_json(f.at("prior"), f.name("prior"), source);
  f.no_unknown_keys();
  return p;
}

ModelDefinition read_model_definition(const std::string& path) {
  const nlohmann::json j = parse_json(read_file(path), path);
  JsonFields f(j, "", path);
  if (const std::string format = f.text("format"); format != kModelFileFormat)
    f.fail("format", fmt::format("'{}' is not '{}'", format, kModelFileFormat));
  if (const int version = f.integer<int>("version"); version != kModelFileVersion)
    f.fail("version", fmt::format("{} is not {}", version, kModelFileVersion));
  ModelDefinition d;
  d.path = path;
  d.name = f.text("name");
  if (!valid_model_name(d.name))
    f.fail("name", fmt::format("'{}' is not a model name (a-z, then a-z, 0-9, '_', '-')", d.name));
  d.description = f.text("description", "");
  d.frontal = f.boolean("frontal", false);
  const nlohmann::json& params = f.array("parameters");
  if (params.empty()) f.fail("parameters", "is empty");
  for (size_t i = 0; i < params.size(); ++i)
    d.params.push_back(param_from_json(params[i], fmt::format("parameters[{}]", i), path));
  const ParamSpec spec = [&] {
    try {
      return ParamSpec(d.params);
    } catch (const ParamError& e) {
      throw ParamError(fmt::format("{}: parameters: {}", path, e.what()));
    }
  }();
  if (f.has("presets")) {
    const nlohmann::json& presets = f.array("presets");
    std::set<std::string> names;
    for (size_t i = 0; i < presets.size(); ++i) {
      const std::string where = fmt::format("presets[{}]", i);
      JsonFields pf(presets[i], where, path);
      Preset preset{pf.text("name"), pf.text("description", ""), {}};
      if (!names.insert(preset.name).second) pf.fail("name", fmt::format("'{}' is given twice", preset.name));
      JsonFields values(pf.at("values"), pf.name("values"), path);
      for (const auto& [name, value] : pf.at("values").items()) preset.values[name] = values.number(name);
      pf.no_unknown_keys();
      try {
        spec.from_map(preset.values);
      } catch (const ParamError& e) {
        throw ParamError(fmt::format("{}: {} ('{}'): {}", path, where, preset.name, e.what()));
      }
      d.presets.push_back(std::move(preset));
    }
  }
  if (f.has("design_prior")) {
    JsonFields df(f.at("design_prior"), "design_prior", path);
    DesignPrior& dp = d.design_prior;
    dp.preset_weight = df.number("preset_weight", dp.preset_weight);
    dp.blend = df.number("blend", dp.blend);
    dp.redraw = df.number("redraw", dp.redraw);
    dp.jitter = df.number("jitter", dp.jitter);
    dp.graded = df.boolean("graded", dp.graded);
    dp.log_scales = df.boolean("log_scales", dp.log_scales);
    if (df.has("preset_weights")) {
      JsonFields weights(df.at("preset_weights"), df.name("preset_weights"), path);
      for (const auto& item : df.at("preset_weights").items()) {
        const std::string name = item.key();  // not a structured binding: clang 14 cannot capture those
        if (std::none_of(d.presets.begin(), d.presets.end(), [&](const Preset& p) { return p.name == name; }))
          weights.fail(name, "is not a preset");
        dp.preset_weights[name] = weights.number(name);
      }
    }
    df.no_unknown_keys();
    try {
      dp.validate();
    } catch (const ParamError& e) {
      throw ParamError(fmt::format("{}: {}", path, e.what()));
    }
  }
  const std::string dir = std::filesystem::absolute(path).parent_path().lexically_normal().string();
  d.generator = generator_from_json(f.at("generator"), "generator", path, dir);
  d.generator.model = d.name;
  for (const Param& p : d.params) d.generator.param_names.push_back(p.name);
  f.no_unknown_keys();
  return d;
}

std::unique_ptr<ProceduralModel> make_external_model(ModelDefinition definition) {
  return std::make_unique<ExternalModel>(std::move(definition));
}

}  // namespace procspace
