// Background decoding, mesh generation and rendering (OSMesa Renderer, one per worker thread), or packing
// the mesh for the GL view (RenderJob::meshOnly). A request
// is a batch of jobs; a new batch cancels the queued jobs of the previous one (stale requests), so the UI
// thread never waits and the newest point is always next. Results come back as queued signals.
#pragma once
#include <QImage>
#include <QObject>
#include <QString>
#include <QThread>
#include <atomic>
#include <deque>
#include <list>
#include <memory>
#include <mutex>

#include "procspace/explorer/view_mesh.hpp"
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

class RenderWorker : public QObject {
  Q_OBJECT
 public:
  explicit RenderWorker(std::shared_ptr<const train::ModelSpace> space);
  ~RenderWorker() override;

  // Thread safe. Replaces every queued job with `jobs`; returns the batch's generation.
  uint64_t submit(std::vector<RenderJob> jobs);
  void setSpace(std::shared_ptr<const train::ModelSpace> space);  // thread safe; cancels queued jobs

 signals:
  void ready(const procspace::explorer::RenderResult& result);
  void batchDone(quint64 generation);

 private slots:
  void drain();

 private:
  RenderResult run(const RenderJob& job, uint64_t generation,
                   const std::shared_ptr<const train::ModelSpace>& space);
  struct CachedMesh {
    Params raw;
    std::shared_ptr<const Mesh> mesh;
    std::shared_ptr<const ViewMesh> packed;  // made on the first meshOnly job
  };
  CachedMesh& meshFor(const Params& raw, const train::ModelSpace& space);

  mutable std::mutex mutex_;
  std::deque<RenderJob> queue_;
  uint64_t generation_ = 0;
  std::shared_ptr<const train::ModelSpace> space_;
  std::unique_ptr<Renderer> renderer_;  // created and used on the worker thread only
  std::list<CachedMesh> meshes_;        // small LRU, worker thread only
};

// Owns a RenderWorker on its own QThread; stops and joins it on destruction.
class RenderThread {
 public:
  explicit RenderThread(std::shared_ptr<const train::ModelSpace> space, const QString& name);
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
