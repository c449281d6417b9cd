#include "procspace/models/param_groups.hpp"

#include <algorithm>

namespace procspace {

std::vector<ParamGroup> group_params(const ParamSpec& spec) {
  std::vector<ParamGroup> groups;
  for (size_t i = 0; i < spec.size(); ++i) {
    const std::string& name = spec[i].name;
    const size_t dot = name.find('.');
    const std::string group = dot == std::string::npos ? std::string("general") : name.substr(0, dot);
    auto it =
        std::find_if(groups.begin(), groups.end(), [&](const ParamGroup& g) { return g.name == group; });
    if (it == groups.end()) {
      groups.push_back({group, {}});
      it = groups.end() - 1;
    }
    it->indices.push_back(i);
  }
  return groups;
}

}  // namespace procspace
