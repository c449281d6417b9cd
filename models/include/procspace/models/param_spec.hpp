// Ordered, named, bounded parameters of a procedural model, and normalization to [0,1].
#pragma once
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace procspace {

// How random draws pick one parameter (the design prior, docs/FORMATS.md): a point mass at the value that
// means "absent" with probability `absent`, else a draw from `kind` over [lo, hi] (a sub-range of the
// parameter's; both NaN: the whole range).
struct ParamPrior {
  enum class Kind { kUniform, kLogUniform, kCount };  // kCount: uniform, then rounded with prob. `snap`
  Kind kind = Kind::kUniform;
  double lo = std::numeric_limits<double>::quiet_NaN(), hi = std::numeric_limits<double>::quiet_NaN();
  double absent = 0.0;                                             // probability of absent_value
  double absent_value = std::numeric_limits<double>::quiet_NaN();  // raw value; NaN: the minimum
  double snap = 0.9;  // kCount: probability that a draw is rounded to the nearest integer
  // A parameter with an absent mass; while it is absent this one is idle and drawn at inactive_value() (the
  // panels' width without panels): a part's settings do not vary when the part is not there.
  std::string needs = {};
  // Optional parts and counts keep one preset's value in a blend instead of interpolating (no fragments).
  bool discrete() const { return kind == Kind::kCount || absent > 0.0; }
};
const char* prior_kind_name(ParamPrior::Kind kind);  // "uniform", "log-uniform", "count"

struct Param {
  std::string name;  // dotted group path, e.g. "body.height"
  double min = 0.0;
  double max = 1.0;
  double default_value = 0.0;
  std::string description;
  ParamPrior prior{};
  double prior_lo() const { return std::isnan(prior.lo) ? min : prior.lo; }
  double prior_hi() const { return std::isnan(prior.hi) ? max : prior.hi; }
  double absent_value() const { return std::isnan(prior.absent_value) ? min : prior.absent_value; }
  double inactive_value() const { return prior.absent > 0.0 ? absent_value() : default_value; }
};

// Raw (unnormalized) parameter values, one per Param, in spec order.
using Params = std::vector<double>;

class ParamSpec {
 public:
  ParamSpec() = default;
  // Throws ParamError on duplicates, min >= max, a bad default or a prior outside the range.
  explicit ParamSpec(std::vector<Param> params);

  size_t size() const { return params_.size(); }
  const Param& operator[](size_t i) const { return params_[i]; }
  const std::vector<Param>& params() const { return params_; }
  std::optional<size_t> find(const std::string& name) const;
  size_t index_of(const std::string& name) const;  // throws ParamError naming an unknown parameter

  Params defaults() const;
  // A stable 16-hex-digit FNV-1a hash of names, ranges and defaults: changes whenever the spec does (the
  // prior is not hashed: it changes which shapes are drawn, not what a parameter vector means).
  std::string hash() const;

  // Throws ParamError naming the first parameter that is NaN/inf or outside [min, max]; also checks size.
  void validate(const Params& raw) const;
  // raw -> [0,1] per parameter, and back (clamped to the range).
  std::vector<double> normalize(const Params& raw) const;
  Params denormalize(const std::vector<double>& unit) const;
  // The design a decoded latent point shows (issue 12): counts (ParamPrior::kCount) rounded to whole
  // elements, and each optional part made absent where its value is nearer the absent value than any value
  // in use (the prior's range, widened by the exemplars' present values: a model's presets) or, for a count,
  // rounds to fewer elements than any in use: no sliver of a lid, no lone panel. Throws as validate() does.
  Params whole_parts(const Params& raw, const std::vector<Params>& exemplars = {}) const;
  // Defaults overridden by name; throws ParamError for unknown names or bad values.
  Params from_map(const std::map<std::string, double>& values) const;

 private:
  std::vector<Param> params_;
  std::map<std::string, size_t> index_;
};

}  // namespace procspace
