#include "procspace/explorer/render_worker.hpp"

#include <QMetaObject>
#include <chrono>
#include <cmath>
#include <numbers>

#include "procspace/features/renderer.hpp"
#include "procspace/models/error.hpp"

namespace procspace::explorer {
namespace {

constexpr size_t kMeshCacheSize = 24;

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

QImage render_orbit(Renderer& renderer, const Mesh& mesh, const Orbit& orbit, int width, int height) {
  const double az = orbit.azimuth * std::numbers::pi / 180.0;
  const double el = std::clamp(orbit.elevation, -89.0, 89.0) * std::numbers::pi / 180.0;
  View view;
  view.direction = Eigen::Vector3f(float(std::cos(el) * std::sin(az)), float(std::sin(el)),
                                   float(std::cos(el) * std::cos(az)));
  view.up = Eigen::Vector3f::UnitY();
  view.orthographic = false;
  const double zoom = std::clamp(orbit.zoom, 1.0, 4.0);
  const int fw = std::min(Renderer::kMaxRenderSize, int(std::lround(width * zoom)));
  const int fh = std::min(Renderer::kMaxRenderSize, int(std::lround(height * zoom)));
  const Image image = renderer.shaded(mesh, view, fw, fh);
  QImage frame(image.pixels.data(), image.width, image.height, image.width * 3, QImage::Format_RGB888);
  if (fw == width && fh == height) return frame.copy();
  return frame.copy((fw - width) / 2, (fh - height) / 2, width, height);
}

RenderWorker::RenderWorker(std::shared_ptr<const train::ModelSpace> space) : space_(std::move(space)) {
  qRegisterMetaType<procspace::explorer::RenderResult>();
}

RenderWorker::~RenderWorker() = default;

uint64_t RenderWorker::submit(std::vector<RenderJob> jobs) {
  uint64_t generation;
  {
    std::lock_guard lock(mutex_);
    generation = ++generation_;
    queue_.assign(std::make_move_iterator(jobs.begin()), std::make_move_iterator(jobs.end()));
  }
  QMetaObject::invokeMethod(this, &RenderWorker::drain, Qt::QueuedConnection);
  return generation;
}

void RenderWorker::setSpace(std::shared_ptr<const train::ModelSpace> space) {
  std::lock_guard lock(mutex_);
  ++generation_;
  queue_.clear();
  space_ = std::move(space);
}

void RenderWorker::drain() {
  for (;;) {
    RenderJob job;
    uint64_t generation;
    std::shared_ptr<const train::ModelSpace> space;
    bool last;
    {
      std::lock_guard lock(mutex_);
      if (queue_.empty()) return;  // a newer batch's drain() call already ran, or the batch was cancelled
      job = std::move(queue_.front());
      queue_.pop_front();
      generation = generation_;
      space = space_;
      last = queue_.empty();
    }
    emit ready(run(job, generation, space));
    if (last) emit batchDone(generation);
  }
}

RenderWorker::CachedMesh& RenderWorker::meshFor(const Params& raw, const train::ModelSpace& space) {
  for (auto it = meshes_.begin(); it != meshes_.end(); ++it) {
    if (it->raw == raw) {
      meshes_.splice(meshes_.begin(), meshes_, it);
      return meshes_.front();
    }
  }
  meshes_.push_front({raw, std::make_shared<const Mesh>(space.generate(raw)), nullptr});
  if (meshes_.size() > kMeshCacheSize) meshes_.pop_back();
  return meshes_.front();
}

RenderResult RenderWorker::run(const RenderJob& job, uint64_t generation,
                               const std::shared_ptr<const train::ModelSpace>& space) {
  RenderResult r;
  r.id = job.id;
  r.generation = generation;
  r.latent = job.latent;
  try {
    auto t0 = std::chrono::steady_clock::now();
    r.raw = job.raw.empty() ? space->decode(job.latent) : job.raw;
    r.decode_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    CachedMesh& cached = meshFor(r.raw, *space);
    r.generate_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    if (job.meshOnly) {
      if (!cached.packed) cached.packed = std::make_shared<const ViewMesh>(pack_view_mesh(*cached.mesh));
      r.mesh = cached.packed;
    } else {
      if (!renderer_) renderer_ = make_offscreen_renderer();
      r.image = render_orbit(*renderer_, *cached.mesh, job.orbit, job.width, job.height);
    }
    r.render_ms = ms_since(t0);
  } catch (const std::exception& e) {
    r.image = QImage();
    r.mesh.reset();
    r.error = QString::fromStdString(e.what());
  }
  return r;
}

RenderThread::RenderThread(std::shared_ptr<const train::ModelSpace> space, const QString& name)
    : worker_(new RenderWorker(std::move(space))) {
  thread_.setObjectName(name);
  worker_->moveToThread(&thread_);
  QObject::connect(&thread_, &QThread::finished, worker_, &QObject::deleteLater);
  thread_.start();
}

RenderThread::~RenderThread() {
  worker_->setSpace(nullptr);
  thread_.quit();
  thread_.wait();
}

}  // namespace procspace::explorer
