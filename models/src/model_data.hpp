// The preset tables in models/data/*.json, compiled into the library as text (models/CMakeLists.txt).
#pragma once
#include <string_view>

namespace procspace::model_data {

extern const std::string_view containers_presets;  // containers_presets.json
extern const std::string_view trees_species;       // trees_species.json

}  // namespace procspace::model_data
