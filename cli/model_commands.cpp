#include "commands.hpp"
namespace procspace::cli {
void add_model_commands(CLI::App&) {}
}  // namespace procspace::cli
