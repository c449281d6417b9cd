// Latent points for the comparison sheets of Yumer et al. 2015, Figures 9 and 10: shapes uniformly sampled
// along a latent line through the box centre, or over a 2D slice of the latent box.
#pragma once
#include <string>
#include <vector>

#include "procspace/features/image.hpp"
#include "procspace/train/bundle.hpp"

namespace procspace::train {

// `count` points uniformly spaced on the line through the latent box centre with direction `direction`
// (|direction| = code, any non-zero length), from where it leaves the box on one side to the other (the
// "two extremes along this vector" of Figure 10). Throws Error for count < 2, a zero or NaN direction, or a
// direction whose length is not the bundle's code size.
RowMatrixF latent_line(const Bundle& bundle, const std::vector<double>& direction, int count);

// A count x count grid over latent axes (axis_u, axis_v) spanning the box, the other axes at the box centre;
// row-major with axis_u fastest (first row: lowest axis_v). Throws Error for count < 2 or bad or equal axes.
RowMatrixF latent_slice(const Bundle& bundle, int axis_u, int axis_v, int count);

// Tiles (one per row of `latent`, all the same size) on a labelled sheet with `title` above. A slice
// (axis_u, axis_v >= 0: latent_slice's count x count points) shows z_v falling from top to bottom and z_u
// rising from left to right, the axis names and each row's and column's value on the margins; otherwise the
// tiles stand in rows of `columns`, each labelled with its latent point. Anti-aliased text sized to the
// tiles. Throws Error for no tiles, tiles of different sizes, a tile count that is not latent's row count, or
// a slice whose point count is not a square.
struct LatentSheetLabels {
  std::string title;
  int axis_u = -1;
  int axis_v = -1;
  int columns = 8;
};
Image compose_latent_sheet(const std::vector<Image>& tiles, const RowMatrixF& latent,
                           const LatentSheetLabels& labels);

}  // namespace procspace::train
