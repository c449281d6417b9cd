// File > Export mesh on a worker thread: generates the model's mesh and writes it (OBJ+MTL, PLY or GLB by
// extension) with models/mesh_io, whose writers go through atomic_file.hpp, so the UI never waits and an
// interrupted export leaves no half-written file.
#pragma once
#include <QObject>
#include <QString>
#include <QThread>
#include <memory>

#include "procspace/train/model_space.hpp"

namespace procspace::explorer {

class MeshExporter : public QObject {
  Q_OBJECT
 public:
  explicit MeshExporter(QObject* parent = nullptr);
  ~MeshExporter() override;  // waits for a running export to finish

  // Starts writing raw's mesh to path. Returns false (and starts nothing) while another export runs.
  bool start(std::shared_ptr<const train::ModelSpace> space, Params raw, const QString& path);
  bool busy() const { return thread_ != nullptr; }

 signals:
  void finished(const QString& path, qint64 triangles);
  void failed(const QString& path, const QString& message);

 private:
  QThread* thread_ = nullptr;
};

}  // namespace procspace::explorer
