// Ordered, named, bounded parameters of a procedural model, and normalization to [0,1].
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace procspace {

struct Param {
  std::string name;  // dotted group path, e.g. "body.height"
  double min = 0.0;
  double max = 1.0;
  double default_value = 0.0;
  std::string description;
};

// Raw (unnormalized) parameter values, one per Param, in spec order.
using Params = std::vector<double>;

class ParamSpec {
 public:
  ParamSpec() = default;
  explicit ParamSpec(std::vector<Param> params);  // throws ParamError on duplicates, min >= max, bad default

  size_t size() const { return params_.size(); }
  const Param& operator[](size_t i) const { return params_[i]; }
  const std::vector<Param>& params() const { return params_; }
  std::optional<size_t> find(const std::string& name) const;
  size_t index_of(const std::string& name) const;  // throws ParamError naming an unknown parameter

  Params defaults() const;
  // A stable 16-hex-digit FNV-1a hash of names, ranges and defaults: changes whenever the spec does.
  std::string hash() const;

  // Throws ParamError naming the first parameter that is NaN/inf or outside [min, max]; also checks size.
  void validate(const Params& raw) const;
  // raw -> [0,1] per parameter, and back (clamped to the range).
  std::vector<double> normalize(const Params& raw) const;
  Params denormalize(const std::vector<double>& unit) const;
  // Defaults overridden by name; throws ParamError for unknown names or bad values.
  Params from_map(const std::map<std::string, double>& values) const;

 private:
  std::vector<Param> params_;
  std::map<std::string, size_t> index_;
};

}  // namespace procspace
