#include "procspace/models/param_spec.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "procspace/models/error.hpp"

namespace procspace {

const char* prior_kind_name(ParamPrior::Kind kind) {
  switch (kind) {
    case ParamPrior::Kind::kUniform:
      return "uniform";
    case ParamPrior::Kind::kLogUniform:
      return "log-uniform";
    case ParamPrior::Kind::kCount:
      return "count";
  }
  return "?";
}

namespace {

void validate_prior(const Param& p) {
  const ParamPrior& q = p.prior;
  const double lo = p.prior_lo(), hi = p.prior_hi(), absent = p.absent_value();
  const auto fail = [&](const std::string& what) {
    throw ParamError(fmt::format("parameter '{}': prior {}", p.name, what));
  };
  if (std::isnan(q.lo) != std::isnan(q.hi)) fail("needs both lo and hi, or neither");
  if (!(lo >= p.min && hi <= p.max && lo < hi))
    fail(fmt::format("range [{}, {}] is not inside [{}, {}] with lo < hi", lo, hi, p.min, p.max));
  if (q.kind == ParamPrior::Kind::kLogUniform && !(lo > 0.0)) fail("log-uniform needs lo > 0");
  if (!(q.absent >= 0.0 && q.absent <= 1.0)) fail(fmt::format("absent = {} is not in [0, 1]", q.absent));
  if (!(q.snap >= 0.0 && q.snap <= 1.0)) fail(fmt::format("snap = {} is not in [0, 1]", q.snap));
  if (!(absent >= p.min && absent <= p.max))
    fail(fmt::format("absent value {} is outside the range", absent));
}

}  // namespace

ParamSpec::ParamSpec(std::vector<Param> params) : params_(std::move(params)) {
  for (size_t i = 0; i < params_.size(); ++i) {
    const Param& p = params_[i];
    if (p.name.empty()) throw ParamError(fmt::format("parameter {} has an empty name", i));
    if (!(p.min < p.max))
      throw ParamError(fmt::format("parameter '{}': min {} is not below max {}", p.name, p.min, p.max));
    if (!(p.default_value >= p.min && p.default_value <= p.max))
      throw ParamError(
          fmt::format("parameter '{}': default {} outside [{}, {}]", p.name, p.default_value, p.min, p.max));
    validate_prior(p);
    if (!index_.emplace(p.name, i).second)
      throw ParamError(fmt::format("parameter '{}' is defined twice", p.name));
  }
  for (const Param& p : params_) {
    if (p.prior.needs.empty()) continue;
    const auto it = index_.find(p.prior.needs);
    if (it == index_.end() || !(params_[it->second].prior.absent > 0.0))
      throw ParamError(
          fmt::format("parameter '{}': prior needs '{}', which is not a parameter with an absent mass",
                      p.name, p.prior.needs));
  }
}

std::optional<size_t> ParamSpec::find(const std::string& name) const {
  auto it = index_.find(name);
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

size_t ParamSpec::index_of(const std::string& name) const {
  auto i = find(name);
  if (!i) throw ParamError(fmt::format("unknown parameter '{}'", name));
  return *i;
}

Params ParamSpec::defaults() const {
  Params out;
  out.reserve(params_.size());
  for (const Param& p : params_) out.push_back(p.default_value);
  return out;
}

std::string ParamSpec::hash() const {
  // FNV-1a 64 with a mistyped offset basis (standard: 14695981039346656037); kept: bundles record these
  // hashes.
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const std::string& s) {
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xff) * 1099511628211ull;
  };
  for (const Param& p : params_) {
    mix(p.name);
    mix(fmt::format("{:.9g} {:.9g} {:.9g}", p.min, p.max, p.default_value));
  }
  return fmt::format("{:016x}", h);
}

void ParamSpec::validate(const Params& raw) const {
  if (raw.size() != params_.size())
    throw ParamError(fmt::format("expected {} parameters, got {}", params_.size(), raw.size()));
  for (size_t i = 0; i < raw.size(); ++i) {
    const Param& p = params_[i];
    if (!std::isfinite(raw[i]))
      throw ParamError(fmt::format("parameter '{}' is not a finite number", p.name));
    if (raw[i] < p.min || raw[i] > p.max)
      throw ParamError(fmt::format("parameter '{}' = {} is outside [{}, {}]", p.name, raw[i], p.min, p.max));
  }
}

std::vector<double> ParamSpec::normalize(const Params& raw) const {
  validate(raw);
  std::vector<double> unit(raw.size());
  for (size_t i = 0; i < raw.size(); ++i)
    unit[i] = (raw[i] - params_[i].min) / (params_[i].max - params_[i].min);
  return unit;
}

Params ParamSpec::denormalize(const std::vector<double>& unit) const {
  if (unit.size() != params_.size())
    throw ParamError(fmt::format("expected {} normalized parameters, got {}", params_.size(), unit.size()));
  Params raw(unit.size());
  for (size_t i = 0; i < unit.size(); ++i) {
    if (!std::isfinite(unit[i]))
      throw ParamError(fmt::format("normalized parameter '{}' is not a finite number", params_[i].name));
    const double t = std::clamp(unit[i], 0.0, 1.0);
    // Clamped again: min + t (max - min) can round just past max.
    raw[i] =
        std::clamp(params_[i].min + t * (params_[i].max - params_[i].min), params_[i].min, params_[i].max);
  }
  return raw;
}

Params ParamSpec::whole_parts(const Params& raw, const std::vector<Params>& exemplars) const {
  validate(raw);
  Params out = raw;
  for (size_t i = 0; i < params_.size(); ++i) {
    const Param& p = params_[i];
    double& v = out[i];
    if (p.prior.absent > 0.0) {
      double lo = p.prior_lo(), hi = p.prior_hi();
      for (const Params& e : exemplars)
        if (e.at(i) != p.absent_value()) lo = std::min(lo, e[i]), hi = std::max(hi, e[i]);
      const double a = p.absent_value();
      if (p.prior.kind == ParamPrior::Kind::kCount) {  // fewer elements than any design has: none
        v = std::round(v);
        if ((a < lo && v < lo) || (a > hi && v > hi)) v = a;
      } else if (std::abs(v - a) < std::max({lo - v, v - hi, 0.0})) {
        v = a;
      }
    }
    if (p.prior.kind == ParamPrior::Kind::kCount) v = std::clamp(std::round(v), p.min, p.max);
  }
  return out;
}

Params ParamSpec::from_map(const std::map<std::string, double>& values) const {
  Params raw = defaults();
  for (const auto& [name, value] : values) raw[index_of(name)] = value;
  validate(raw);
  return raw;
}

}  // namespace procspace
