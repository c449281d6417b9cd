// PLACEHOLDER: the sampling commands are registered here once they exist.
#include "commands.hpp"
namespace procspace::cli {
void add_sampling_commands(CLI::App&) {}
}  // namespace procspace::cli
