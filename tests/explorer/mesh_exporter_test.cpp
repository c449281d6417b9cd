// File > Export runs on a worker: the file it writes reads back as the model's mesh, and a failure comes
// back as a message naming the problem, with no file left behind.
#include "procspace/explorer/mesh_exporter.hpp"

#include <gtest/gtest.h>

#include <QEventLoop>
#include <QTimer>
#include <filesystem>

#include "common/random_bundle.hpp"
#include "procspace/models/mesh_io.hpp"
#include "qt_app.hpp"

namespace procspace::explorer {
namespace {

struct Outcome {
  bool done = false;
  QString error;
  qint64 triangles = 0;
};

Outcome run_export(const std::shared_ptr<const train::ModelSpace>& space, const Params& raw,
                   const QString& path) {
  testing::qt_app();
  MeshExporter exporter;
  Outcome out;
  QEventLoop loop;
  QObject::connect(&exporter, &MeshExporter::finished, [&](const QString&, qint64 triangles) {
    out = {true, {}, triangles};
    loop.quit();
  });
  QObject::connect(&exporter, &MeshExporter::failed, [&](const QString&, const QString& message) {
    out = {true, message, 0};
    loop.quit();
  });
  EXPECT_TRUE(exporter.start(space, raw, path));
  EXPECT_TRUE(exporter.busy());
  EXPECT_FALSE(exporter.start(space, raw, path)) << "a second export must wait for the first";
  QTimer::singleShot(120000, &loop, &QEventLoop::quit);
  loop.exec();
  EXPECT_FALSE(exporter.busy());
  return out;
}

TEST(MeshExporter, WritesAFileThatReadsBackAsTheModelsMesh) {
  auto space =
      std::make_shared<const train::ModelSpace>(procspace::testing::make_test_bundle(), "test-bundle");
  const std::string dir = std::string(PROCSPACE_BINARY_DIR) + "/test_out/explorer_export";
  std::filesystem::create_directories(dir);
  const Params raw = space->decode(Eigen::VectorXf::Zero(space->dimensions()));
  const Mesh expected = space->generate(raw);
  for (const char* name : {"model.ply", "model.glb"}) {
    const std::string path = dir + "/" + name;
    std::filesystem::remove(path);
    const Outcome out = run_export(space, raw, QString::fromStdString(path));
    ASSERT_TRUE(out.done) << "the export did not finish";
    ASSERT_TRUE(out.error.isEmpty()) << out.error.toStdString();
    EXPECT_EQ(out.triangles, qint64(expected.triangle_count()));
    const Mesh back = read_mesh(path);
    EXPECT_EQ(back.triangle_count(), expected.triangle_count()) << path;
    EXPECT_EQ(back.vertex_count(), expected.vertex_count()) << path;
  }
}

TEST(MeshExporter, FailureComesBackAsAMessage) {
  auto space =
      std::make_shared<const train::ModelSpace>(procspace::testing::make_test_bundle(), "test-bundle");
  const Params raw = space->decode(Eigen::VectorXf::Zero(space->dimensions()));
  const std::string path = std::string(PROCSPACE_BINARY_DIR) + "/test_out/explorer_export/no/such/dir/m.ply";
  const Outcome out = run_export(space, raw, QString::fromStdString(path));
  ASSERT_TRUE(out.done);
  EXPECT_FALSE(out.error.isEmpty());
  EXPECT_FALSE(std::filesystem::exists(path));
  const Outcome bad = run_export(space, raw, QString::fromStdString(path + ".xyz"));
  EXPECT_FALSE(bad.error.isEmpty()) << "an unknown extension must fail";
}

}  // namespace
}  // namespace procspace::explorer
