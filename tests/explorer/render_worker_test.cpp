// The render workers share one MeshCache: a mesh a worker made (a thumbnail, a prefetch) is what another
// worker shows, not made again; a prefetch job emits no result; steps_ahead walks the navigator.
#include "procspace/explorer/render_worker.hpp"

#include <gtest/gtest.h>

#include <QEventLoop>
#include <QTimer>

#include "common/random_bundle.hpp"
#include "procspace/explorer/explorer_controller.hpp"
#include "qt_app.hpp"

namespace procspace::explorer {
namespace {

// Submits jobs and runs the event loop until the batch is done; returns the results it emitted.
std::vector<RenderResult> run_batch(RenderWorker* worker, std::vector<RenderJob> jobs) {
  std::vector<RenderResult> results;
  QEventLoop loop;
  const auto ready =
      QObject::connect(worker, &RenderWorker::ready, [&](const RenderResult& r) { results.push_back(r); });
  const auto done = QObject::connect(worker, &RenderWorker::batchDone, [&](quint64) { loop.quit(); });
  QTimer::singleShot(60'000, &loop, &QEventLoop::quit);  // a hang fails below instead of blocking the suite
  worker->submit(std::move(jobs));
  loop.exec();
  QObject::disconnect(ready);
  QObject::disconnect(done);
  return results;
}

TEST(RenderWorker, WorkersShareTheMeshesTheyMakeAndAPrefetchEmitsNothing) {
  testing::qt_app();
  const auto space = std::make_shared<const train::ModelSpace>(procspace::testing::make_test_bundle(), "b");
  auto meshes = std::make_shared<MeshCache>();
  RenderThread a(space, meshes, "a"), b(space, meshes, "b");
  RenderJob prefetch;
  prefetch.latent = Eigen::Vector3f(0.1f, -0.2f, 0.3f);
  prefetch.prefetch = true;
  EXPECT_TRUE(run_batch(a.worker(), {prefetch}).empty());
  const Params raw = space->decode(prefetch.latent);
  const std::optional<CachedMesh> made = meshes->find(raw);
  ASSERT_TRUE(made.has_value());
  EXPECT_FALSE(made->packed);

  RenderJob show = prefetch;
  show.prefetch = false;
  show.meshOnly = true;
  const std::vector<RenderResult> shown = run_batch(b.worker(), {show});
  ASSERT_EQ(shown.size(), 1u);
  ASSERT_TRUE(shown[0].mesh) << shown[0].error.toStdString();
  const std::optional<CachedMesh> after = meshes->find(raw);
  ASSERT_TRUE(after.has_value());
  EXPECT_EQ(after->mesh, made->mesh);  // the same mesh object: worker b did not generate it again
  EXPECT_EQ(after->packed, shown[0].mesh);
  EXPECT_EQ(meshes->size(), 1u);
}

TEST(RenderWorker, StepsAheadIsTheArrowPressedThatOftenClampedToTheBox) {
  const train::LatentBox box{Eigen::Vector3f(-1, -1, -1), Eigen::Vector3f(1, 1, 1)};
  train::LatentNavigator navigator(box);
  const train::Move up{1, 1};
  EXPECT_TRUE(steps_ahead(navigator, up, 0).isApprox(navigator.current()));
  train::LatentNavigator walked = navigator;
  walked.apply(up);
  walked.apply(up);
  EXPECT_TRUE(steps_ahead(navigator, up, 2).isApprox(walked.current()));
  EXPECT_FLOAT_EQ(steps_ahead(navigator, up, 2).y(), 0.4f);  // two steps of 0.1 x the extent 2
  EXPECT_FLOAT_EQ(steps_ahead(navigator, up, 50).y(), 1.0f);
  EXPECT_TRUE(navigator.current().isZero());  // the navigator itself does not move
}

}  // namespace
}  // namespace procspace::explorer
