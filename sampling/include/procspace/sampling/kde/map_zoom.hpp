// How far the map's icons lie from the model at the view's centre as the user zooms in about it (Talton et
// al. 2009 §4: alternatives differ from the selection in proportion to the zoom; §6.1: alpha follows zoom).
#pragma once
#include <vector>

#include "procspace/features/feature_extractor.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/sampling/kde/map_session.hpp"

namespace procspace::kde {

struct ZoomDistance {
  double zoom = 1.0;
  size_t icons = 0;          // icons in view other than the centre model itself
  size_t transient = 0;      // of those, transient landmarks
  double mean = 0.0;         // mean FeatureExtractor::distance (chi-square) to the centre model
  double sd = 0.0;           // standard deviation of those distances
  double mean_params = 0.0;  // mean Euclidean distance in normalized parameters, for reference
  bool exhausted = false;    // the placement rounds ran out before the target
};

// Zooms `session` to each of `zooms` in turn about its current centre (one session, as a user zooms in:
// icons placed at one zoom stay) and measures its icons against M(centre). The centre model's own icon is
// left out. Throws Error when the model or the extractor fails on an icon.
std::vector<ZoomDistance> distance_vs_zoom(MapSession& session, const ProceduralModel& model,
                                           FeatureExtractor& extractor, const std::vector<double>& zooms);

}  // namespace procspace::kde
