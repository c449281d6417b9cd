// Autoencoder epoch time on a Containers-sized dataset (1000 x (72 + 600)) and torch-free decode latency.
// Peer: bench/train_peer.py (same network and step in PyTorch). Args: LibTorch/OpenBLAS threads. Training
// runs in the plugin libprocspace_torch.so (found beside this binary in bin/), loaded on the first call.
#include <benchmark/benchmark.h>

#include <chrono>
#include <string>

#include "procspace/train/autoencoder.hpp"
#include "procspace/train/bundle.hpp"

namespace {

using namespace procspace::train;

const TrainingData& containers_sized() {
  static const TrainingData data = make_synthetic_data(1000, 72, 600, 1);
  return data;
}

void BM_FinetuneEpoch(benchmark::State& state) {
  TrainOptions o;
  o.pretrain_epochs = 0;
  o.finetune_epochs = 3;
  o.threads = static_cast<int>(state.range(0));
  load_torch_plugin();  // the dlopen of LibTorch (about 0.5 s) stays out of the timing
  double wall_s = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(train_autoencoder(containers_sized(), o));
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  // Wall time per fine-tuning epoch (thread oversubscription shows in wall time, not CPU time).
  state.counters["epoch_ms"] = 1e3 * wall_s / (static_cast<double>(state.iterations()) * o.finetune_epochs);
}
BENCHMARK(BM_FinetuneEpoch)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_DecodePointTorchFree(benchmark::State& state) {
  TrainOptions o;
  o.pretrain_epochs = 0;
  o.finetune_epochs = 1;
  static const Bundle bundle = train_autoencoder(containers_sized(), o);
  Eigen::VectorXf z = Eigen::VectorXf::Zero(3);
  for (auto _ : state) {
    z(0) += 1e-6f;
    benchmark::DoNotOptimize(decode_params(bundle, z));
  }
}
BENCHMARK(BM_DecodePointTorchFree)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
