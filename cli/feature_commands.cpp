// PLACEHOLDER: the feature commands are registered here once they exist.
#include "commands.hpp"
namespace procspace::cli {
void add_feature_commands(CLI::App&) {}
}  // namespace procspace::cli
