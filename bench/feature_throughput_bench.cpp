// Feature extraction throughput (issue 15, part 3): extract_features over a batch of design-prior shapes with
// THREADS workers, the pipeline's path, as shapes/s of wall time and CPU ms a shape (the process, llvmpipe's
// and OpenCV's threads included), with the llvmpipe rasterizer threads a context gets and a hash of the
// features, so that two builds run side by side must print the same hash. LP_NUM_THREADS, when set, is
// llvmpipe's. Usage: feature_throughput_bench MODEL SHAPES THREADS [ROUNDS] (each figure the best round).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "procspace/features/feature_extractor.hpp"
#include "procspace/features/renderer.hpp"

namespace procspace {
namespace {

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

double load_average() {
  std::ifstream in("/proc/loadavg");
  double one = -1.0;
  in >> one;
  return one;
}

// Threads of this process whose name starts with "llvmpipe" (Mesa names its rasterizer threads so).
int llvmpipe_threads() {
  int n = 0;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::string name;
    std::ifstream(task.path() / "comm") >> name;
    n += name.rfind("llvmpipe", 0) == 0;
  }
  return n;
}

uint64_t fnv(uint64_t h, const void* data, size_t size) {
  for (size_t i = 0; i < size; ++i) h = (h ^ static_cast<const uint8_t*>(data)[i]) * 0x100000001b3ull;
  return h;
}

int run(const std::string& name, int shapes, int threads, int rounds) {
  const ProceduralModel& m = model(name);
  std::vector<Params> raw;
  for (int s = 0; s < shapes; ++s) raw.push_back(m.random(1000 + s));
  int rasterizers = 0;
  {
    make_feature_extractor(name, {});  // reads or learns the texton dictionary, untimed
    const auto renderer = make_offscreen_renderer();
    rasterizers = llvmpipe_threads();
  }
  double best_wall = 1e300, best_cpu = 1e300;
  const double load_before = load_average();
  uint64_t hash = 0xcbf29ce484222325ull;
  for (int r = 0; r < rounds; ++r) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu = process_cpu_s();
    const std::vector<std::vector<float>> rows = extract_features(m, raw, {}, threads);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    best_wall = std::min(best_wall, wall);
    best_cpu = std::min(best_cpu, process_cpu_s() - cpu);
    if (r == 0)
      for (const auto& row : rows) hash = fnv(hash, row.data(), row.size() * sizeof(float));
  }
  const char* lp = std::getenv("LP_NUM_THREADS");
  fmt::print(
      "{:<10} threads {}  LP_NUM_THREADS {:<5} llvmpipe threads/context {}  {:6.1f} shapes/s wall  {:6.2f} "
      "ms "
      "CPU/shape  load {:.1f}-{:.1f}  features {:016x}\n",
      name, threads, lp ? lp : "unset", rasterizers, double(shapes) / best_wall, 1e3 * best_cpu / shapes,
      load_before, load_average(), hash);
  return 0;
}

}  // namespace
}  // namespace procspace

int main(int argc, char** argv) {
  const int shapes = argc > 2 ? std::atoi(argv[2]) : 0, threads = argc > 3 ? std::atoi(argv[3]) : 0;
  const int rounds = argc > 4 ? std::atoi(argv[4]) : 3;
  if (argc < 4 || shapes < 1 || threads < 1 || rounds < 1) {
    fmt::print(stderr, "usage: feature_throughput_bench MODEL SHAPES THREADS [ROUNDS] (positive)\n");
    return 2;
  }
  return procspace::run(argv[1], shapes, threads, rounds);
}
