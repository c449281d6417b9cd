// The plugin's only exported entry point: the table of LibTorch functions the loader (src/torch_plugin.cpp)
// checks and calls. Loading this library loads libtorch_cpu and, through it, OpenCV highgui and Qt5: only in
// the process that trains, never linked into an executable.
#include "autoencoder_torch.hpp"
#include "torch_plugin.hpp"

extern "C" __attribute__((visibility("default"))) const procspace::train::TorchPluginTable*
procspace_torch_plugin_table() {
  namespace backend = procspace::train::torch_backend;
  static const procspace::train::TorchPluginTable table = [] {
    procspace::train::TorchPluginTable t;
    t.train_autoencoder = &backend::train_autoencoder;
    t.configure_threads = &backend::configure_threads;
    t.weighted_reconstruction_error = &backend::weighted_reconstruction_error;
    t.corrupt_inputs = &backend::corrupt_inputs;
    t.torch_parameter_shapes = &backend::torch_parameter_shapes;
    t.decode_params_with_torch = &backend::decode_params_with_torch;
    return t;
  }();
  return &table;
}
