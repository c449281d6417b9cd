// The C-tree drawn radially (Yumer et al. 2015, Figure 4): root at the center, depth as radius, leaves evenly
// spread by angle; selected leaves red, the others grey.
#pragma once
#include <vector>

#include "procspace/features/image.hpp"
#include "procspace/sampling/ctree.hpp"

namespace procspace {

// size x size RGB image on white. selected: one flag per leaf (empty: none). Throws ValidationError if
// selected has the wrong size or size < 64.
Image plot_ctree(const CTree& tree, const std::vector<bool>& selected, int size = 1024);

}  // namespace procspace
