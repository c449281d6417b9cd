// A LibTorch plugin built from other sources: its table has another ABI version, so the loader must reject
// it with an Error naming the version (torch_plugin_test.cpp).
#include "torch_plugin.hpp"

extern "C" __attribute__((visibility("default"))) const procspace::train::TorchPluginTable*
procspace_torch_plugin_table() {
  static const procspace::train::TorchPluginTable table = [] {
    procspace::train::TorchPluginTable t;
    t.abi_version = procspace::train::kTorchPluginAbiVersion + 1000;
    return t;
  }();
  return &table;
}
