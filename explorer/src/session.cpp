#include "procspace/explorer/session.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/json_read.hpp"

namespace procspace::explorer {
namespace {

using nlohmann::json;

void check_point(const Eigen::VectorXf& z, int dimensions, const std::string& what) {
  if (z.size() != dimensions)
    throw ValidationError(fmt::format("{} has {} coordinates, expected {}", what, z.size(), dimensions));
  for (Eigen::Index i = 0; i < z.size(); ++i)
    if (!std::isfinite(z[i])) throw ValidationError(fmt::format("{}: coordinate {} is not finite", what, i));
}

json point_json(const Eigen::VectorXf& z) {
  json a = json::array();
  for (Eigen::Index i = 0; i < z.size(); ++i) a.push_back(z[i]);
  return a;
}

Eigen::VectorXf parse_point(const json& j, const std::string& what) {
  if (!j.is_array() || j.empty())
    throw FormatError(fmt::format("{} must be a non-empty array of numbers", what));
  Eigen::VectorXf z(static_cast<Eigen::Index>(j.size()));
  for (size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_number()) throw FormatError(fmt::format("{}[{}] is not a number", what, i));
    z[static_cast<Eigen::Index>(i)] = j[i].get<float>();
  }
  return z;
}

const json& member(const json& j, const char* key, const std::string& where) {
  auto it = j.find(key);
  if (it == j.end()) throw FormatError(fmt::format("{}: missing \"{}\"", where, key));
  return *it;
}

}  // namespace

void ExplorerState::validate(int dimensions) const {
  check_point(current, dimensions, "current point");
  if (!(step > 0.0 && step <= 1.0)) throw ValidationError(fmt::format("step {} is outside (0, 1]", step));
  for (size_t i = 0; i < saved.size(); ++i) {
    if (saved[i].name.empty()) throw ValidationError(fmt::format("saved model {} has an empty name", i));
    check_point(saved[i].latent, dimensions, fmt::format("saved model '{}'", saved[i].name));
  }
  for (size_t i = 0; i < sliders.size(); ++i)
    if (!(sliders[i] >= 0.0 && sliders[i] <= 1.0))
      throw ValidationError(fmt::format("slider {} has value {}, outside [0, 1]", i, sliders[i]));
  for (size_t i = 0; i < map.size(); ++i)
    if (!(map[i] >= 0.0 && map[i] <= 1.0))
      throw ValidationError(fmt::format("map selection {} has value {}, outside [0, 1]", i, map[i]));
}

std::string session_to_json(const Session& s) {
  json saved = json::array();
  for (const SavedModel& m : s.state.saved)
    saved.push_back({{"name", m.name}, {"latent", point_json(m.latent)}});
  const json j = {{"format", kSessionFormat},   {"version", kSessionVersion},
                  {"bundle", s.bundle_path},    {"current", point_json(s.state.current)},
                  {"step", s.state.step},       {"saved", saved},
                  {"sliders", s.state.sliders}, {"map", s.state.map}};
  return j.dump(2) + "\n";
}

Session parse_session_json(const std::string& text) {
  const std::string where = "session";
  const json j = parse_json(text, where);
  if (!j.is_object()) throw FormatError("session: the top level is not a JSON object");
  const json& format = member(j, "format", where);
  if (!format.is_string() || format.get<std::string>() != kSessionFormat)
    throw FormatError(fmt::format("session: \"format\" must be \"{}\"", kSessionFormat));
  const json& version = member(j, "version", where);
  if (!version.is_number_integer() || json_integer<int64_t>(version, "version", where) != kSessionVersion)
    throw FormatError(
        fmt::format("session: version {} is not supported (expected {})", version.dump(), kSessionVersion));
  Session s;
  const json& bundle = member(j, "bundle", where);
  if (!bundle.is_string()) throw FormatError("session: \"bundle\" must be a string");
  s.bundle_path = bundle.get<std::string>();
  s.state.current = parse_point(member(j, "current", where), "session: \"current\"");
  const json& step = member(j, "step", where);
  if (!step.is_number()) throw FormatError("session: \"step\" must be a number");
  s.state.step = step.get<double>();
  const json& saved = member(j, "saved", where);
  if (!saved.is_array()) throw FormatError("session: \"saved\" must be an array");
  for (size_t i = 0; i < saved.size(); ++i) {
    const std::string w = fmt::format("session: saved[{}]", i);
    if (!saved[i].is_object()) throw FormatError(w + " is not an object");
    const json& name = member(saved[i], "name", w);
    if (!name.is_string()) throw FormatError(w + ": \"name\" must be a string");
    s.state.saved.push_back(
        {name.get<std::string>(), parse_point(member(saved[i], "latent", w), w + ".latent")});
  }
  if (auto it = j.find("sliders"); it != j.end()) {
    if (!it->is_array()) throw FormatError("session: \"sliders\" must be an array");
    for (size_t i = 0; i < it->size(); ++i) {
      if (!(*it)[i].is_number()) throw FormatError(fmt::format("session: sliders[{}] is not a number", i));
      s.state.sliders.push_back((*it)[i].get<double>());
    }
  }
  if (auto it = j.find("map"); it != j.end()) {
    if (!it->is_array()) throw FormatError("session: \"map\" must be an array");
    for (size_t i = 0; i < it->size(); ++i) {
      if (!(*it)[i].is_number()) throw FormatError(fmt::format("session: map[{}] is not a number", i));
      s.state.map.push_back((*it)[i].get<double>());
    }
  }
  try {
    s.state.validate(static_cast<int>(s.state.current.size()));
  } catch (const ValidationError& e) {
    throw FormatError(fmt::format("session: {}", e.what()));
  }
  return s;
}

void write_session(const Session& session, const std::string& path) {
  write_file_atomically(path, session_to_json(session));
}

Session read_session(const std::string& path) {
  const std::string text = read_file(path);
  try {
    return parse_session_json(text);
  } catch (const FormatError& e) {
    throw FormatError(fmt::format("{}: {}", path, e.what()));
  }
}

}  // namespace procspace::explorer
