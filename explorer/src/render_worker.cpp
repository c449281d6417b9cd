#include "procspace/explorer/render_worker.hpp"

#include <QMetaObject>
#include <chrono>
#include <cmath>
#include <numbers>

#include "procspace/features/renderer.hpp"
#include "procspace/models/error.hpp"

namespace procspace::explorer {
namespace {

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

RenderWorker::RenderWorker(std::shared_ptr<const train::ModelSpace> space, std::shared_ptr<MeshCache> meshes)
    : space_(std::move(space)), meshes_(std::move(meshes)) {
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

void RenderWorker::setSpace(std::shared_ptr<const train::ModelSpace> space,
                            std::shared_ptr<MeshCache> meshes) {
  std::lock_guard lock(mutex_);
  ++generation_;
  queue_.clear();
  space_ = std::move(space);
  meshes_ = std::move(meshes);
}

void RenderWorker::drain() {
  for (;;) {
    RenderJob job;
    uint64_t generation;
    std::shared_ptr<const train::ModelSpace> space;
    std::shared_ptr<MeshCache> meshes;
    bool last;
    {
      std::lock_guard lock(mutex_);
      if (queue_.empty()) return;  // a newer batch's drain() call already ran, or the batch was cancelled
      job = std::move(queue_.front());
      queue_.pop_front();
      generation = generation_;
      space = space_;
      meshes = meshes_;
      last = queue_.empty();
    }
    RenderResult result = run(job, generation, space, *meshes);
    if (!job.prefetch) emit ready(result);
    if (last) emit batchDone(generation);
  }
}

RenderResult RenderWorker::run(const RenderJob& job, uint64_t generation,
                               const std::shared_ptr<const train::ModelSpace>& space, MeshCache& meshes) {
  RenderResult r;
  r.id = job.id;
  r.generation = generation;
  r.latent = job.latent;
  try {
    auto t0 = std::chrono::steady_clock::now();
    r.raw = job.raw.empty() ? space->decode(job.latent) : job.raw;
    r.decode_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    CachedMesh cached;
    if (std::optional<CachedMesh> hit = meshes.find(r.raw)) {
      cached = *std::move(hit);
    } else {
      cached.mesh = std::make_shared<const Mesh>(space->generate(r.raw));
      meshes.add(r.raw, cached);
    }
    r.generate_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    if (job.prefetch) return r;
    if (job.meshOnly) {
      if (!cached.packed) {
        cached.packed = std::make_shared<const ViewMesh>(pack_view_mesh(*cached.mesh));
        meshes.add(r.raw, cached);
      }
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

RenderThread::RenderThread(std::shared_ptr<const train::ModelSpace> space, std::shared_ptr<MeshCache> meshes,
                           const QString& name)
    : worker_(new RenderWorker(std::move(space), std::move(meshes))) {
  thread_.setObjectName(name);
  worker_->moveToThread(&thread_);
  QObject::connect(&thread_, &QThread::finished, worker_, &QObject::deleteLater);
  thread_.start();
}

RenderThread::~RenderThread() {
  worker_->setSpace(nullptr, nullptr);
  thread_.quit();
  thread_.wait();
}

}  // namespace procspace::explorer
