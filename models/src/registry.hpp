// Factories of the built-in rule sets (defined in containers.cpp and trees.cpp).
#pragma once
#include <memory>

#include "procspace/models/procedural_model.hpp"

namespace procspace {

std::unique_ptr<ProceduralModel> make_containers();
std::unique_ptr<ProceduralModel> make_trees();

}  // namespace procspace
