#include "procspace/explorer/mesh_exporter.hpp"

#include <QMetaObject>

#include "procspace/models/mesh_io.hpp"

namespace procspace::explorer {

MeshExporter::MeshExporter(QObject* parent) : QObject(parent) {}

MeshExporter::~MeshExporter() {
  if (thread_ == nullptr) return;
  thread_->wait();
  delete thread_;  // its queued completion is dropped with this object
}

bool MeshExporter::start(std::shared_ptr<const train::ModelSpace> space, Params raw, const QString& path) {
  if (thread_ != nullptr || !space) return false;
  thread_ = QThread::create([this, space = std::move(space), raw = std::move(raw), path] {
    QString error;
    qint64 triangles = 0;
    try {
      const Mesh mesh = space->generate(raw);
      write_mesh(mesh, path.toStdString());
      triangles = qint64(mesh.triangle_count());
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    QMetaObject::invokeMethod(
        this,
        [this, path, error, triangles] {
          if (thread_ != nullptr) {
            thread_->wait();
            thread_->deleteLater();
            thread_ = nullptr;
          }
          if (error.isEmpty())
            emit finished(path, triangles);
          else
            emit failed(path, error);
        },
        Qt::QueuedConnection);
  });
  thread_->setObjectName("explorer-export");
  thread_->start();
  return true;
}

}  // namespace procspace::explorer
