// A rule set's design prior written as a table (issue 12): one row per parameter whose prior is not uniform
// over its whole range, applied to the spec's parameters before the ParamSpec is built.
#pragma once
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "procspace/models/error.hpp"
#include "procspace/models/param_spec.hpp"

namespace procspace {

inline constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

struct PriorRange {
  double lo, hi;  // kNone: the parameter's range
};

struct PriorEntry {
  std::string_view name;
  ParamPrior::Kind kind;
  double lo, hi;                // kNone: the parameter's range
  double absent, absent_value;  // absent_value kNone: the minimum
};

// Throws ParamError naming a row whose parameter is not in `params`.
inline void apply_priors(std::vector<Param>& params, std::span<const PriorEntry> rows) {
  for (const PriorEntry& row : rows) {
    const auto it =
        std::find_if(params.begin(), params.end(), [&](const Param& p) { return p.name == row.name; });
    if (it == params.end()) throw ParamError(fmt::format("prior table: unknown parameter '{}'", row.name));
    it->prior.kind = row.kind;
    it->prior.lo = row.lo, it->prior.hi = row.hi;
    it->prior.absent = row.absent, it->prior.absent_value = row.absent_value;
  }
}

}  // namespace procspace
