// Finds, loads (once) and checks the LibTorch plugin, and forwards the [plugin] functions of autoencoder.hpp
// to it. No executable links LibTorch: libtorch_cpu, and the highgui and Qt5 it needs on Debian, enter only
// the memory of a process that trains, when it first does.
#include "torch_plugin.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>

#include "procspace/models/error.hpp"

#ifndef PROCSPACE_TORCH_PLUGIN_BUILD_PATH
#error "train/CMakeLists.txt defines PROCSPACE_TORCH_PLUGIN_BUILD_PATH (the plugin in the build tree)"
#endif

namespace procspace::train {
namespace {

struct LoadedPlugin {
  std::string path;
  const TorchPluginTable* table = nullptr;
};

// Throws Error when the table was built from other sources than this library (a stale plugin).
void check_table(const TorchPluginTable* t, const std::string& path) {
  if (t == nullptr)
    throw Error(fmt::format("LibTorch plugin {}: {}() returned no table", path, kTorchPluginEntryPoint));
  if (t->abi_version != kTorchPluginAbiVersion)
    throw Error(
        fmt::format("LibTorch plugin {} is stale: ABI version {}, this program needs {}; rebuild the "
                    "procspace_torch target",
                    path, t->abi_version, kTorchPluginAbiVersion));
  if (t->table_size != sizeof(TorchPluginTable) || t->bundle_size != sizeof(Bundle) ||
      t->training_data_size != sizeof(TrainingData) || t->options_size != sizeof(TrainOptions))
    throw Error(fmt::format(
        "LibTorch plugin {} is stale: built with other type sizes (table {}, Bundle {}, "
        "TrainingData {}, TrainOptions {}; here {}, {}, {}, {}); rebuild the procspace_torch target",
        path, t->table_size, t->bundle_size, t->training_data_size, t->options_size, sizeof(TorchPluginTable),
        sizeof(Bundle), sizeof(TrainingData), sizeof(TrainOptions)));
  if (!t->train_autoencoder || !t->configure_threads || !t->weighted_reconstruction_error ||
      !t->corrupt_inputs || !t->torch_parameter_shapes || !t->decode_params_with_torch)
    throw Error(fmt::format("LibTorch plugin {}: its table has an empty entry", path));
}

LoadedPlugin load_first(const std::vector<std::string>& candidates) {
  std::vector<std::string> tried;
  for (const std::string& path : candidates) {
    dlerror();
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* why = dlerror();
      tried.push_back(fmt::format("{} ({})", path, why ? why : "dlopen failed"));
      continue;
    }
    // Never dlclosed: LibTorch does not support being unloaded.
    const auto entry = reinterpret_cast<TorchPluginEntry>(dlsym(handle, kTorchPluginEntryPoint));
    if (entry == nullptr) {
      const char* why = dlerror();
      throw Error(fmt::format("{} is not a ProcSpace LibTorch plugin: no {} ({})", path,
                              kTorchPluginEntryPoint, why ? why : "dlsym failed"));
    }
    const TorchPluginTable* table = entry();
    check_table(table, path);
    return {path, table};
  }
  throw Error(
      fmt::format("cannot load the LibTorch plugin {} (training needs it); tried: {}. Build the "
                  "procspace_torch target or set {} to the plugin's path",
                  kTorchPluginFile,
                  tried.empty() ? std::string("no candidate") : fmt::format("{}", fmt::join(tried, "; ")),
                  kTorchPluginEnv));
}

const LoadedPlugin& plugin() {
  static const LoadedPlugin loaded = load_first(torch_plugin_candidates());  // once; retried if it threw
  return loaded;
}
const TorchPluginTable& backend() {
  return *plugin().table;
}

}  // namespace

std::vector<std::string> torch_plugin_candidates() {
  if (const char* env = std::getenv(kTorchPluginEnv); env != nullptr && *env != '\0') return {env};
  std::vector<std::string> out;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) out.push_back((exe.parent_path() / kTorchPluginFile).string());
  const std::string build_tree = PROCSPACE_TORCH_PLUGIN_BUILD_PATH;
  if (out.empty() || out.front() != build_tree) out.push_back(build_tree);
  return out;
}

std::string load_torch_plugin() {
  return plugin().path;
}

Bundle train_autoencoder(const TrainingData& data, const TrainOptions& options,
                         const ProgressCallback& progress) {
  data.validate();
  Bundle bundle = backend().train_autoencoder(data, options, progress);
  if (bundle.inputs == InputMode::kParamsAndFeatures) bundle.feature_source = data.feature_source;
  bundle.validate();
  return bundle;
}

bool configure_threads(int threads) {
  return backend().configure_threads(threads);
}

double weighted_reconstruction_error(const RowMatrixF& targets, const RowMatrixF& reconstructions,
                                     const Eigen::VectorXf& weights) {
  return backend().weighted_reconstruction_error(targets, reconstructions, weights);
}

RowMatrixF corrupt_inputs(const RowMatrixF& standardized_inputs, int param_dim, DenoiseMode mode,
                          double fraction, uint64_t seed) {
  return backend().corrupt_inputs(standardized_inputs, param_dim, mode, fraction, seed);
}

std::vector<NamedShape> torch_parameter_shapes(const Architecture& architecture) {
  return backend().torch_parameter_shapes(architecture);
}

RowMatrixF decode_params_with_torch(const Bundle& bundle, const RowMatrixF& latent) {
  return backend().decode_params_with_torch(bundle, latent);
}

}  // namespace procspace::train
