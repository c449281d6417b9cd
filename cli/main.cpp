// procspace: the command line. Parses arguments and calls the libraries (cli/*_commands.cpp).
#include <fmt/format.h>

#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.hpp"
#include "procspace/models/error.hpp"

namespace procspace::cli {
namespace {

// Every error is one line on stderr (docs/RELIABILITY.md): CLI11's own messages included.
std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

}  // namespace

}  // namespace procspace::cli

int main(int argc, char** argv) {
  CLI::App app{"ProcSpace: explore procedural models through a learned 3D shape space (Yumer et al. 2015)"};
  app.require_subcommand(1);
  procspace::cli::add_model_commands(app);
  procspace::cli::add_feature_commands(app);
  procspace::cli::add_sampling_commands(app);
  procspace::cli::add_train_commands(app);
  procspace::cli::add_eval_commands(app);
  procspace::cli::add_pipeline_command(app);
  procspace::cli::add_study_commands(app);
  procspace::cli::add_kde_commands(app);
  procspace::cli::add_report_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    // "A subcommand is required" hides the misspelt command it could not match: name that instead.
    const std::vector<std::string> rest = app.remaining(true);
    const bool no_command = app.get_subcommands().empty();
    const std::string what = dynamic_cast<const CLI::RequiredError*>(&e) && no_command && !rest.empty()
                                 ? fmt::format("unknown command '{}'", rest.front())
                                 : procspace::cli::one_line(e.what());
    fmt::print(stderr, "procspace: {} (see --help)\n", what);
    return 2;
  } catch (const procspace::Error& e) {
    fmt::print(stderr, "procspace: {}\n", procspace::cli::one_line(e.what()));
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {  // the file system refused: no bug of ours
    fmt::print(stderr, "procspace: {}\n", procspace::cli::one_line(e.what()));
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "procspace: internal error: {}\n", procspace::cli::one_line(e.what()));
    return 1;
  }
  return 0;
}
