#include "commands.hpp"

namespace procspace::cli {

CLI::App* add_command(CLI::App& app, const std::string& name, const std::string& description, Action action) {
  CLI::App* sub = app.add_subcommand(name, description);
  sub->callback(std::move(action));
  return sub;
}

}  // namespace procspace::cli
