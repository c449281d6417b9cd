// KDE CSV (sampling/kde/csv.hpp): free width and values, and a fixed width in [0,1].
#include "fuzz_support.hpp"
#include "procspace/sampling/kde/csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace procspace;
  const std::string text = fuzz::as_string(data, size);
  fuzz::expect_only_procspace_errors([&] { kde::parse_kde_csv(text, "fuzz", {-1, false}); });
  fuzz::expect_only_procspace_errors([&] {
    const Eigen::MatrixXd m = kde::parse_kde_csv(text, "fuzz", {3, true});
    if (m.cols() != 3 || (m.array() < 0.0).any() || (m.array() > 1.0).any()) __builtin_trap();
  });
  return 0;
}
