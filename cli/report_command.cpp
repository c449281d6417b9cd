// report: a run's page (train/report.hpp).
#include <fmt/format.h>

#include <memory>

#include "commands.hpp"
#include "procspace/train/report.hpp"

namespace procspace::cli {

void add_report_command(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* report =
      add_command(app, "report", "redraw a pipeline run's figures and write RUN_DIR/report.html",
                  [dir] { fmt::print("wrote {}\n", train::write_run_report(*dir)); });
  report->add_option("run_dir", *dir, "the folder of a procspace pipeline run")
      ->required()
      ->check(CLI::ExistingDirectory);
}

}  // namespace procspace::cli
