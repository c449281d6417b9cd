// procspace-explorer --bench: latency figures measured in the running window (docs/BENCHMARKS.md):
// arrow press to updated main view, to all twelve thumbnails, cold thumbnails, the same arrow pressed again
// (after its shapes two steps ahead were prefetched), and an interpolation drag.
#include <QElapsedTimer>
#include <QEventLoop>
#include <QTimer>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "main_window_ids.hpp"
#include "procspace/explorer/main_window.hpp"
#include "procspace/explorer/widgets.hpp"
#include "procspace/train/latent_quality.hpp"

namespace procspace::explorer {
using namespace main_window_ids;
namespace {

// The value at fraction q of the sorted values (nearest rank); 0 for none.
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

}  // namespace

int MainWindow::runBench() {
  if (!controller_) {
    std::fprintf(stderr, "procspace-explorer --bench: no bundle is open\n");
    return 2;
  }
  auto waitUntil = [this](const std::function<bool()>& done, int timeoutMs) {
    QElapsedTimer t;
    t.start();
    while (!done()) {
      if (t.elapsed() > timeoutMs) return false;
      QEventLoop loop;
      QTimer::singleShot(5, &loop, &QEventLoop::quit);
      connect(this, &MainWindow::mainViewUpdated, &loop, &QEventLoop::quit);
      connect(this, &MainWindow::thumbnailsDone, &loop, &QEventLoop::quit);
      loop.exec();
    }
    return true;
  };
  if (!waitUntil([this] { return isIdle(); }, 120000)) return 3;

  std::vector<double> arrow, thumbs, cold, ready, shown, againArrow, againThumbs;
  std::vector<int> rendered, againRendered;
  constexpr int kTrials = 15;
  for (int i = 0; i < kTrials; ++i) {
    controller_->randomize(1000 + uint64_t(i));
    if (!waitUntil([this] { return isIdle(); }, 60000)) return 3;
    train::Move m = kMoves[size_t(i) % std::size(kMoves)];
    if (controller_->navigator().next(m) == controller_->state().current) m.direction = -m.direction;
    const int cachedBefore = thumbnails_.size();
    QElapsedTimer t;
    t.start();
    controller_->move(m);
    bool mainDone = false;
    QMetaObject::Connection c = connect(this, &MainWindow::mainViewUpdated, this, [&] {
      if (!mainDone) arrow.push_back(double(t.nsecsElapsed()) / 1e6);
      mainDone = true;
    });
    if (!waitUntil([&] { return mainDone && !thumbsPending_; }, 60000)) return 3;
    disconnect(c);
    ready.push_back(meshReadyMs_);
    shown.push_back(mainShownMs_ - meshReadyMs_);
    thumbs.push_back(double(t.nsecsElapsed()) / 1e6);
    rendered.push_back(thumbnails_.size() - cachedBefore);
    // Cold: all 12 arrow thumbnails of this point rendered again.
    thumbnails_.clear();
    t.restart();
    requestThumbnails();
    if (!waitUntil([&] { return !thumbsPending_; }, 60000)) return 3;
    cold.push_back(double(t.nsecsElapsed()) / 1e6);
    // A user's pause of 2 s (the prefetch runs), then the same arrow again.
    waitUntil([] { return false; }, 2000);
    if (controller_->navigator().next(m) == controller_->state().current) continue;  // at the box edge
    const int cachedAgain = thumbnails_.size();
    mainDone = false;
    t.restart();
    controller_->move(m);
    c = connect(this, &MainWindow::mainViewUpdated, this, [&] {
      if (!mainDone) againArrow.push_back(double(t.nsecsElapsed()) / 1e6);
      mainDone = true;
    });
    if (!waitUntil([&] { return mainDone && !thumbsPending_; }, 60000)) return 3;
    disconnect(c);
    againThumbs.push_back(double(t.nsecsElapsed()) / 1e6);
    againRendered.push_back(thumbnails_.size() - cachedAgain);
  }
  std::printf("bench: %d trials, GL main view %dx%d px, thumbnails %dx%d px (%s)\n", kTrials,
              int(view_->width() * view_->devicePixelRatioF()),
              int(view_->height() * view_->devicePixelRatioF()), ArrowTile::kThumbSize, ArrowTile::kThumbSize,
              qPrintable(QString::fromStdString(space_->model().name())));
  std::printf("arrow press -> updated main view: median %.1f ms, p90 %.1f ms\n", train::median(arrow),
              percentile(arrow, 0.9));
  std::printf(
      "  of which request -> packed mesh back from the worker (decode, generate, pack): median %.1f ms; mesh "
      "back -> GL frame on screen (upload, draw, window composition): median %.1f ms\n",
      train::median(ready), train::median(shown));
  std::vector<double> renderedD(rendered.begin(), rendered.end());
  std::printf(
      "arrow press -> all 12 thumbnails refreshed (median %.0f new, rest cached): median %.1f ms, p90 %.1f "
      "ms\n",
      train::median(renderedD), train::median(thumbs), percentile(thumbs, 0.9));
  std::printf(
      "12 thumbnails re-rendered (image cache cleared, meshes still cached): median %.1f ms, p90 %.1f ms\n",
      train::median(cold), percentile(cold, 0.9));
  std::vector<double> againRenderedD(againRendered.begin(), againRendered.end());
  std::printf(
      "the same arrow again after a 2 s pause (%zu trials): -> updated main view median %.1f ms, p90 %.1f "
      "ms; "
      "-> all 12 thumbnails (median %.0f new) median %.1f ms, p90 %.1f ms\n",
      againArrow.size(), train::median(againArrow), percentile(againArrow, 0.9),
      train::median(againRenderedD), train::median(againThumbs), percentile(againThumbs, 0.9));

  // Interpolation: four saved models, the handle dragged around a circle at 60 input events per second.
  for (int i = 0; i < 4; ++i) {
    controller_->randomize(2000 + uint64_t(i));
    controller_->saveCurrent(QString("bench %1").arg(i + 1));
  }
  if (!waitUntil([this] { return isIdle(); }, 60000)) return 3;
  int updates = 0;
  QMetaObject::Connection c = connect(this, &MainWindow::mainViewShown, this, [&] { ++updates; });
  int inputs = 0;
  dragKey_ = controller_->beginGesture();
  QElapsedTimer t;
  t.start();
  QTimer drag;
  connect(&drag, &QTimer::timeout, this, [&] {
    const double a = 0.004 * double(t.elapsed());
    interpolation_->dragTo(Eigen::Vector2d(0.6 * std::cos(a), 0.6 * std::sin(a)));
    ++inputs;
  });
  drag.start(16);
  waitUntil([&] { return t.elapsed() > 4000; }, 10000);
  drag.stop();
  const double seconds = double(t.elapsed()) / 1000.0;
  disconnect(c);
  std::printf(
      "interpolation drag: %.1f main-view updates/s (%d input events/s; each update shows the newest "
      "blend that was requested when its render started)\n",
      updates / seconds, int(inputs / seconds));
  return 0;
}

}  // namespace procspace::explorer
