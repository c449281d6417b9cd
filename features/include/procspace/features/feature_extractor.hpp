// Shape feature vectors f of Yumer et al. 2015 ("Shape features"): for 3D models the light field descriptor
// (Chen et al. 2003) with shape context (Belongie et al. 2002), for 2D renders (Trees) the shape context of
// the silhouette plus a texton histogram (Leung & Malik 2001).
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "procspace/features/feature_options.hpp"
#include "procspace/features/image.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/mesh.hpp"
#include "procspace/models/procedural_model.hpp"

namespace procspace {

class Renderer;

// What an extractor looks at: light-field silhouettes (views x 0/255 masks), or for the Trees 2D path the
// front silhouette (1 mask) and the grey front render (front_render(), background kShadedBackground).
struct FeatureImages {
  std::vector<Image> silhouettes;
  Image front;
};

// Not thread safe (it owns a Renderer, made on first use): use one extractor per thread.
class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;
  virtual const std::string& model() const = 0;
  // Fixed for given options. Light field: "view<i>.shape_context" (shape_context.bins() each, i =
  // 0..views-1). Trees 2D: "front.shape_context" (bins()), then "front.textons" (textons.textons).
  virtual const std::vector<FeatureBlock>& layout() const = 0;
  size_t size() const;  // sum of the layout's block sizes

  // Render step alone. Throws ValidationError for an empty mesh, Error when it cannot be rendered.
  virtual FeatureImages render(const Mesh& mesh) = 0;
  // Describe step alone: every block is a normalized histogram (sums to 1, or all zeros for an empty view).
  // Throws Error when the images do not match the layout.
  virtual std::vector<float> describe(const FeatureImages& images) const = 0;
  // describe(render(mesh)): size() finite values.
  std::vector<float> extract(const Mesh& mesh);

  // Chi-square distance (shape_context.hpp) over the whole vector, i.e. the sum over blocks; each block
  // contributes at most 1. Throws Error when a or b is not size() long.
  float distance(const std::vector<float>& a, const std::vector<float>& b) const;
};

// The light field, or for a frontal model (Trees) as options.tree_features says (feature_layout). For the
// Trees 2D path this reads or learns the texton dictionary (learning renders options.texton_training_shapes
// trees, a few seconds, once per cache). Throws ParamError for an unknown model, Error for bad options or
// when no renderer can be made.
std::unique_ptr<FeatureExtractor> make_feature_extractor(const std::string& model,
                                                         const FeatureOptions& options);

// The Trees texton dictionary described at FeatureOptions::texton_dictionary (read, or learned and written).
TextonDictionary trees_texton_dictionary(const FeatureOptions& options, Renderer& renderer);

// A shape of a batch that failed: index into the batch and the reason (message "shape <index>: <reason>").
struct FeatureBatchError : Error {
  FeatureBatchError(size_t index, const std::string& reason);
  size_t index;
  std::string reason;
};

// Called after each shape with (shapes done, total), serialized (one call at a time), from worker threads.
using FeatureProgress = std::function<void(size_t done, size_t total)>;

// Generates and describes raw[i] for every i with `threads` workers (one extractor and renderer each), rows
// in input order. Throws FeatureBatchError for the lowest failing index (bad params, empty mesh...).
std::vector<std::vector<float>> extract_features(const ProceduralModel& model, const std::vector<Params>& raw,
                                                 const FeatureOptions& options, int threads = 1,
                                                 const FeatureProgress& progress = {});

}  // namespace procspace
