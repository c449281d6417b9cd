// PLACEHOLDER: the train commands are registered here once they exist.
#include "commands.hpp"
namespace procspace::cli {
void add_train_commands(CLI::App&) {}
}  // namespace procspace::cli
