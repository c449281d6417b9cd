// Parameters grouped by their dotted prefix ("body.height" -> "body"; no dot: "general"), in spec order: the
// sections of a sliders interface.
#pragma once
#include <string>
#include <vector>

#include "procspace/models/param_spec.hpp"

namespace procspace {

struct ParamGroup {
  std::string name;
  std::vector<size_t> indices;  // into the spec
};
std::vector<ParamGroup> group_params(const ParamSpec& spec);

}  // namespace procspace
