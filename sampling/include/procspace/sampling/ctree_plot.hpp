// The C-tree drawn as a radial cladogram (Yumer et al. 2015, Figure 4): the root at the centre, leaves evenly
// by angle on the outer circle in the tree's order, an internal node at a radius by its height, each major
// subtree in its own colour; selected leaves as dark ticks; optional shape thumbnails per major subtree.
#pragma once
#include <functional>
#include <vector>

#include "procspace/features/image.hpp"
#include "procspace/sampling/ctree.hpp"

namespace procspace {

// size x size RGB image on white. selected: one flag per leaf (empty: none). Throws ValidationError if
// selected has the wrong size or size < 64.
Image plot_ctree(const CTree& tree, const std::vector<bool>& selected, int size = 1024);

// A thumbnail of leaf i (RGB or gray, any size; drawn scaled to the thumbnail box), e.g. a rendered shape.
using LeafThumbnailFn = std::function<Image(size_t leaf)>;
// As above, plus `thumbnails` thumbnails on a ring outside the tree, shared among the (up to 8) major
// subtrees, at leaves evenly spread over each (selected leaves preferred), each joined to its leaf by a line
// and framed in its subtree's colour. Throws ValidationError as above or
// for a thumbnail that is empty or not 1 or 3 channels.
Image plot_ctree(const CTree& tree, const std::vector<bool>& selected, const LeafThumbnailFn& thumbnail,
                 size_t thumbnails, int size = 1024);

}  // namespace procspace
