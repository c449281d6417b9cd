// Newick C-trees (sampling/ctree.hpp parse_newick): a tree parsed validates and survives a round trip.
#include <optional>

#include "fuzz_support.hpp"
#include "procspace/sampling/ctree.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace procspace;
  const std::string text = fuzz::as_string(data, size);
  std::optional<CTree> tree;
  fuzz::expect_only_procspace_errors([&] { tree = parse_newick(text); });
  if (!tree) return 0;
  // A parsed tree is valid and its Newick reads back with the same leaves: any throw here is a finding.
  tree->validate();
  const CTree back = parse_newick(to_newick(*tree));
  if (back.labels != tree->labels) __builtin_trap();
  return 0;
}
