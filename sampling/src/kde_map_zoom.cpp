#include "procspace/sampling/kde/map_zoom.hpp"

#include <cmath>

namespace procspace::kde {
namespace {

std::vector<float> features_of(const ProceduralModel& model, FeatureExtractor& extractor,
                               const Eigen::VectorXd& unit) {
  return extractor.extract(
      model.generate(model.spec().denormalize({unit.data(), unit.data() + unit.size()})));
}

}  // namespace

std::vector<ZoomDistance> distance_vs_zoom(MapSession& session, const ProceduralModel& model,
                                           FeatureExtractor& extractor, const std::vector<double>& zooms) {
  const Eigen::VectorXd centre_params = session.map().manifold(session.centre());
  const std::vector<float> centre = features_of(model, extractor, centre_params);
  std::vector<ZoomDistance> out;
  for (double zoom : zooms) {
    session.set_zoom(zoom);
    const MapRefresh r = session.refresh();
    ZoomDistance z;
    z.zoom = session.zoom();
    z.exhausted = r.exhausted();
    double sum = 0.0, sum_sq = 0.0, sum_params = 0.0;
    for (const MapIcon& icon : r.icons) {
      const double params = (icon.params - centre_params).norm();
      if (params == 0.0) continue;  // the centre model itself
      const double d = extractor.distance(features_of(model, extractor, icon.params), centre);
      sum += d, sum_sq += d * d, sum_params += params;
      ++z.icons;
      z.transient += icon.transient ? 1 : 0;
    }
    if (z.icons > 0) {
      const double n = static_cast<double>(z.icons);
      z.mean = sum / n;
      z.sd = std::sqrt(std::max(0.0, sum_sq / n - z.mean * z.mean));
      z.mean_params = sum_params / n;
    }
    out.push_back(z);
  }
  return out;
}

}  // namespace procspace::kde
