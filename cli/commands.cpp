#include "commands.hpp"

#include "procspace/models/procedural_model.hpp"

namespace procspace::cli {

CLI::App* add_command(CLI::App& app, const std::string& name, const std::string& description, Action action) {
  CLI::App* sub = app.add_subcommand(name, description);
  sub->callback(std::move(action));
  return sub;
}

CLI::Option* add_model_file_option(CLI::App* sub, std::string* model, const std::string& description) {
  return sub
      ->add_option_function<std::string>(
          "--model-file",
          [model](const std::string& path) {
            const std::string name = register_model_file(path).name();
            if (model) *model = name;
          },
          description)
      ->check(CLI::ExistingFile);
}

void add_model_argument(CLI::App* sub, std::string& model) {
  CLI::Option* name = sub->add_option("model", model, "Model name (procspace models)");
  CLI::Option* file = add_model_file_option(
      sub, &model, "A model file (MODEL.procspace.json, docs/FORMATS.md) instead of a model name");
  name->excludes(file);
  sub->parse_complete_callback([&model] {
    if (model.empty()) throw CLI::RequiredError("a model name or --model-file");
  });
}

}  // namespace procspace::cli
