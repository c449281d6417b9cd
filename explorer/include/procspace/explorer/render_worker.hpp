// Background decoding, mesh generation and rendering (OSMesa Renderer, one per worker thread), or packing
// the mesh for the GL view (RenderJob::meshOnly). A request
// is a batch of jobs; a new batch cancels the queued jobs of the previous one (stale requests), so the UI
// thread never waits and the newest point is always next. Results come back as queued signals. The workers
// share one MeshCache, so a shape made for a thumbnail (or prefetched) shows at once in the main view.
#pragma once
#include <QImage>
#include <QObject>
#include <QString>
#include <QThread>
#include <atomic>
#include <deque>
#include <memory>
#include <mutex>

#include "procspace/explorer/view_mesh.hpp"
#include "procspace/models/lru_cache.hpp"
#include "procspace/train/model_space.hpp"

namespace procspace {
class Renderer;
}

namespace procspace::explorer {

// Camera of the central view: orbit angles (degrees) and zoom (1 = the whole shape fits).
struct Orbit {
  double azimuth = 35.0;
  double elevation = 25.0;
  double zoom = 1.0;
  bool operator==(const Orbit&) const = default;
};

struct RenderJob {
  int id = 0;              // the caller's tag (which view or thumbnail)
  Eigen::VectorXf latent;  // decoded when `raw` is empty
  Params raw;              // raw params (the sliders mode); empty: decode `latent`
  Orbit orbit;
  int width = 128;
  int height = 128;
  bool meshOnly = false;  // pack the mesh for the GL view (RenderResult::mesh) instead of rendering
  bool prefetch = false;  // only make the mesh (into the MeshCache); no result is emitted
};

struct RenderResult {
  int id = 0;
  uint64_t generation = 0;
  Eigen::VectorXf latent;
  Params raw;
  QImage image;                          // null on failure or for a meshOnly job
  std::shared_ptr<const ViewMesh> mesh;  // a meshOnly job's packed mesh; null on failure
  QString error;                         // set on failure
  double decode_ms = 0.0;
  double generate_ms = 0.0;
  double render_ms = 0.0;
};

// A generated mesh and, once a meshOnly job asked for it, its packed form.
struct CachedMesh {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const ViewMesh> packed;
};
// Meshes by raw params, shared by the workers (48 trees of ~100k triangles: ~250 MB).
struct MeshCache : LruCache<Params, CachedMesh> {
  static constexpr size_t kCapacity = 48;
  MeshCache() : LruCache(kCapacity) {}
};

class RenderWorker : public QObject {
  Q_OBJECT
 public:
  RenderWorker(std::shared_ptr<const train::ModelSpace> space, std::shared_ptr<MeshCache> meshes);
  ~RenderWorker() override;

  // Thread safe. Replaces every queued job with `jobs`; returns the batch's generation.
  uint64_t submit(std::vector<RenderJob> jobs);
  // Thread safe; cancels queued jobs. A new model's meshes go into a new cache (meshes of the old one may
  // still arrive in the old).
  void setSpace(std::shared_ptr<const train::ModelSpace> space, std::shared_ptr<MeshCache> meshes);

 signals:
  void ready(const procspace::explorer::RenderResult& result);
  void batchDone(quint64 generation);

 private slots:
  void drain();

 private:
  RenderResult run(const RenderJob& job, uint64_t generation,
                   const std::shared_ptr<const train::ModelSpace>& space, MeshCache& meshes);

  mutable std::mutex mutex_;
  std::deque<RenderJob> queue_;
  uint64_t generation_ = 0;
  std::shared_ptr<const train::ModelSpace> space_;
  std::unique_ptr<Renderer> renderer_;  // created and used on the worker thread only
  std::shared_ptr<MeshCache> meshes_;
};

// Owns a RenderWorker on its own QThread; stops and joins it on destruction.
class RenderThread {
 public:
  RenderThread(std::shared_ptr<const train::ModelSpace> space, std::shared_ptr<MeshCache> meshes,
               const QString& name);
  ~RenderThread();
  RenderWorker* worker() const { return worker_; }

 private:
  QThread thread_;
  RenderWorker* worker_;
};

// Renders a mesh seen from an orbit at width x height (zoom crops the centre of a larger frame).
QImage render_orbit(Renderer& renderer, const Mesh& mesh, const Orbit& orbit, int width, int height);

}  // namespace procspace::explorer

Q_DECLARE_METATYPE(procspace::explorer::RenderResult)
