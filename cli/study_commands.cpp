// study validate / simulate / report / export / migrate: thin wrappers over procspace::study (docs/STUDY.md).
// A study database is an SQLite file or a postgresql:// URI.
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "procspace/models/error.hpp"
#include "procspace/storage/database.hpp"
#include "procspace/study/report.hpp"
#include "procspace/study/simulate.hpp"
#include "procspace/study/study.hpp"
#include "procspace/study/study_db.hpp"
#include "procspace/train/bundle.hpp"
#include "progress.hpp"

namespace procspace::cli {
namespace {

// A database this command created and could not finish, with SQLite's side files.
void remove_database(const std::string& path) {
  std::error_code ignored;
  for (const char* suffix : {"", "-journal", "-wal", "-shm"}) std::filesystem::remove(path + suffix, ignored);
}

// The file a study database location names, for check_outputs: none for a server.
std::string as_file(const std::string& location) {
  return storage::is_postgres_uri(location) ? std::string() : location;
}

// An existing study database file, or a server's URI.
CLI::Validator existing_store() {
  return CLI::Validator(
      [](std::string& s) { return storage::is_postgres_uri(s) ? std::string() : CLI::ExistingFile(s); },
      "FILE|postgresql://...");
}

void add_validate(CLI::App& study) {
  auto path = std::make_shared<std::string>();
  auto print = std::make_shared<bool>(false);
  CLI::App* sub = add_command(study, "validate", "Check a study file; print its groups and task orders", [=] {
    const study::Study s = study::read_study(*path);
    fmt::print("{}: study \"{}\" (model {}, {} tasks, {} Likert items, {}-point)\n", *path, s.name, s.model,
               s.tasks.size(), s.questionnaire.items.size(), s.questionnaire.scale);
    for (const study::Group& g : study::groups(s)) {
      fmt::print("  group {}:", g.name);
      for (size_t t = 0; t < s.tasks.size(); ++t)
        fmt::print(" #{} {} ({})", t + 1, study::to_string(s.tasks[t].kind),
                   study::to_string(study::task_interface(s, g, t)));
      fmt::print("\n");
    }
    if (*print) fmt::print("{}", study::to_json(s));
  });
  sub->add_option("study", *path, "study file (JSON)")->required();
  sub->add_flag("--print", *print, "also print the study as this build reads it");
  add_model_file_option(sub);
}

void add_default(CLI::App& study) {
  auto model = std::make_shared<std::string>("containers");
  auto out = std::make_shared<std::string>();
  CLI::App* sub = add_command(study, "default", "Write the built-in design / replicate study to a file", [=] {
    check_outputs({}, {{"--out", *out, OutputKind::kFile, {".json"}}});
    study::write_study(study::default_study(*model), *out);
    fmt::print("wrote {}\n", *out);
  });
  sub->add_option("--model", *model, "model name")->capture_default_str();
  sub->add_option("--out", *out, "study file to write")->required();
  add_model_file_option(sub, model.get(), "A model file (docs/FORMATS.md) whose model the study is of")
      ->excludes("--model");
}

void add_simulate(CLI::App& study) {
  struct Args {
    std::string model, out, study_file;
    size_t participants = 20;
    uint64_t seed = 1;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = add_command(
      study, "simulate",
      "Run simulated participants (labelled simulated, never user results) into a study DB", [a] {
        const std::string bundle = study::resolve_bundle(a->model);
        // The database is this command's input and output: it is not checked as an input.
        check_outputs({{"--model", bundle}, {"--study", a->study_file}}, {{"--out", as_file(a->out)}});
        // Everything but the database is read first: a damaged bundle or study leaves no new database.
        train::read_bundle(bundle);
        std::optional<study::Study> from_file;
        if (!a->study_file.empty()) from_file = study::read_study(a->study_file);
        const bool db_existed = as_file(a->out).empty() || std::filesystem::exists(a->out);
        study::SimulationSummary r;
        Progress line;
        try {
          study::StudyDb db(a->out);
          const study::Study s = from_file        ? *from_file
                                 : db.has_study() ? db.study()
                                                  : study::default_study(study::bundle_model(bundle));
          study::SimulationOptions options;
          options.seed = a->seed;
          options.progress = [&line](size_t i, size_t n) {
            line.update(fmt::format("simulate: participant {}/{}", i, n));
          };
          r = study::simulate_study(db, s, bundle, a->participants, options);
        } catch (...) {
          if (!db_existed) remove_database(a->out);
          throw;
        }
        line.finish();
        fmt::print(
            "{}: {} simulated participants added, {} resumed; {} events written ({} were already there)\n",
            a->out, r.participants_added, r.participants_resumed, r.events_written, r.events_already_there);
      });
  sub->add_option("--model", a->model, "bundle folder, or a model name for data/bundles/<name>")->required();
  sub->add_option("--participants", a->participants, "simulated participants the DB should hold")
      ->capture_default_str()
      ->check(whole(1, 100000));
  sub->add_option("--out", a->out,
                  "study database: an SQLite file or a postgresql:// URI (processes may share one); an "
                  "interrupted run resumes")
      ->required();
  sub->add_option("--study", a->study_file, "study file (default: the DB's study, else the built-in one)");
  sub->add_option("--seed", a->seed, "seed of new simulated participants")
      ->capture_default_str()
      ->check(seed());
  add_model_file_option(sub);
}

void add_report(CLI::App& study) {
  auto db_path = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto no_features = std::make_shared<bool>(false);
  CLI::App* sub =
      add_command(study, "report", "Table 2-style summary, CSV tables and PNG charts of a study DB", [=] {
        check_outputs({{"db", as_file(*db_path)}}, {{"--out", *out, OutputKind::kFolderInto}});
        const study::StudyDb db(*db_path, study::DbAccess::kReadOnly);
        study::ReportOptions options;
        options.features = !*no_features;
        Progress line;
        options.progress = [&line](const std::string& what) { line.update(fmt::format("report: {}", what)); };
        const study::Report r = study::write_report(db, *out, options);
        line.finish();
        fmt::print("{}: {} participants, {} simulated -> {}/summary.md\n", *db_path, r.people, r.simulated,
                   *out);
      });
  sub->add_option("db", *db_path, "study database (file or postgresql:// URI)")
      ->required()
      ->check(existing_store());
  sub->add_option("--out", *out, "output folder")->required();
  sub->add_flag("--no-features", *no_features, "skip feature distances and image pairs (no renderer needed)");
  add_model_file_option(sub);
}

void add_export(CLI::App& study) {
  auto db_path = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  CLI::App* sub = add_command(study, "export", "One CSV row per logged event, for R / Python", [=] {
    check_outputs({{"db", as_file(*db_path)}}, {{"--out", *out, OutputKind::kFile, {".csv"}}});
    const study::StudyDb db(*db_path, study::DbAccess::kReadOnly);
    const size_t rows = study::export_events_csv(db, *out);
    fmt::print("{}: {} events -> {}\n", *db_path, rows, *out);
  });
  sub->add_option("db", *db_path, "study database (file or postgresql:// URI)")
      ->required()
      ->check(existing_store());
  sub->add_option("--out", *out, "CSV file")->required();
}

void add_migrate(CLI::App& study) {
  auto from = std::make_shared<std::string>();
  auto to = std::make_shared<std::string>();
  CLI::App* sub =
      add_command(study, "migrate", "Copy a study database, e.g. an SQLite file to PostgreSQL", [=] {
        check_outputs({{"from", as_file(*from)}}, {{"to", as_file(*to)}});
        const study::StudyDb source(*from, study::DbAccess::kReadOnly);
        const bool existed = as_file(*to).empty() || std::filesystem::exists(*to);
        try {
          study::StudyDb target(*to);
          target.copy_from(source);
        } catch (...) {
          if (!existed) remove_database(*to);
          throw;
        }
        fmt::print("{} -> {}: {} participants, {} tasks, {} answers, {} events\n", source.path(),
                   storage::redacted(*to), source.participants().size(), source.tasks().size(),
                   source.answers().size(), source.events().size());
      });
  sub->add_option("from", *from, "study database to copy (file or postgresql:// URI)")
      ->required()
      ->check(existing_store());
  sub->add_option("to", *to, "empty or new study database (file or postgresql:// URI)")->required();
}

}  // namespace

void add_study_commands(CLI::App& app) {
  CLI::App* study =
      app.add_subcommand("study", "User-study tooling: validate, simulate, report, export, migrate");
  study->require_subcommand(1);
  add_validate(*study);
  add_default(*study);
  add_simulate(*study);
  add_report(*study);
  add_export(*study);
  add_migrate(*study);
}

}  // namespace procspace::cli
