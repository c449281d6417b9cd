// MainWindow's thumbnails: the arrows' next/last models, the saved models and the map's icons, rendered by
// the thumbnail workers and kept in the ThumbnailCache; then the shapes two steps ahead are prefetched.
#include <QSet>
#include <QTimer>
#include <algorithm>

#include "main_window_ids.hpp"
#include "procspace/explorer/main_window.hpp"
#include "procspace/explorer/map_pane.hpp"
#include "procspace/explorer/widgets.hpp"

namespace procspace::explorer {
using namespace main_window_ids;

void MainWindow::requestThumbnails() {
  if (!controller_ || thumbThreads_.empty()) return;
  if (tabs_->currentIndex() == kMapTab) {
    // The map's icons, rendered from their params (RenderJob::raw).
    std::vector<RenderJob> jobs;
    for (Params& raw : map_->missingThumbnails()) {
      RenderJob job;
      job.id = kMapIconIdBase + int(jobs.size());
      job.raw = std::move(raw);
      job.width = job.height = ArrowTile::kThumbSize;
      jobs.push_back(std::move(job));
    }
    submitThumbnails(std::move(jobs));
    return;
  }
  const ExplorerState& s = controller_->state();
  // The arrows' next models first: the press most likely next shows one of them.
  std::vector<std::pair<int, Eigen::VectorXf>> wanted;
  for (size_t t = 0; t < arrows_.size(); ++t)
    wanted.emplace_back(kArrowIdBase + 2 * int(t), controller_->navigator().next(arrows_[t]->move()));
  for (size_t t = 0; t < arrows_.size(); ++t)
    wanted.emplace_back(kArrowIdBase + 2 * int(t) + 1, controller_->navigator().last(arrows_[t]->move()));
  for (size_t i = 0; i < s.saved.size(); ++i) wanted.emplace_back(kSavedIdBase + int(i), s.saved[i].latent);
  thumbTargets_.clear();
  std::vector<RenderJob> jobs;
  QSet<QString> queued;
  for (const auto& [id, z] : wanted) {
    const QString key = thumbnails_.key(z);
    thumbTargets_.insert(id, key);
    if (id >= kSavedIdBase) continue;  // saved thumbnails are applied in onStateChanged / onThumbReady
    if (thumbnails_.contains(key)) {
      ArrowTile* tile = arrows_[size_t((id - kArrowIdBase) / 2)];
      (id % 2 == 0) ? tile->setNext(thumbnails_.find(key)) : tile->setLast(thumbnails_.find(key));
    }
  }
  for (const auto& [id, z] : wanted) {
    const QString key = thumbnails_.key(z);
    if (thumbnails_.contains(key) || queued.contains(key)) continue;
    queued.insert(key);
    RenderJob job;
    job.id = id;
    job.latent = z;
    job.width = job.height = ArrowTile::kThumbSize;
    jobs.push_back(std::move(job));
  }
  submitThumbnails(std::move(jobs));
}

void MainWindow::submitThumbnails(std::vector<RenderJob> jobs) {
  thumbsPending_ = !jobs.empty();
  thumbsAsked_ = jobs.size();
  thumbsMade_ = 0;
  showThumbProgress();
  if (jobs.empty()) QTimer::singleShot(0, this, &MainWindow::thumbnailsDone);
  std::vector<std::vector<RenderJob>> shares(thumbThreads_.size());
  for (size_t j = 0; j < jobs.size(); ++j) shares[j % shares.size()].push_back(std::move(jobs[j]));
  for (size_t i = 0; i < shares.size(); ++i) {
    // Every worker gets its share, an empty one too: that cancels what it still had queued.
    const bool any = !shares[i].empty();
    const uint64_t generation = thumbThreads_[i]->worker()->submit(std::move(shares[i]));
    thumbGenerations_[i] = any ? generation : 0;
  }
}

void MainWindow::showThumbProgress() {
  thumbProgress_->setVisible(thumbsPending_);
  if (thumbsPending_) thumbProgress_->setText(QString("thumbnails %1/%2").arg(thumbsMade_).arg(thumbsAsked_));
}

void MainWindow::onThumbReady(const RenderResult& r) {
  if (thumbsPending_ && thumbsMade_ < thumbsAsked_) ++thumbsMade_;
  showThumbProgress();
  if (r.image.isNull()) return;  // the main view reports errors; a thumbnail stays empty
  if (r.id >= kMapIconIdBase) {
    map_->setThumbnail(r.raw, r.image);
    return;
  }
  const QString key = thumbnails_.key(r.latent);
  thumbnails_.insert(key, r.image);
  bool savedChanged = false;
  for (auto it = thumbTargets_.constBegin(); it != thumbTargets_.constEnd(); ++it) {
    if (it.value() != key) continue;
    const int id = it.key();
    if (id >= kSavedIdBase) {
      savedChanged = true;
    } else {
      tileImages_.insert(id, r.image);  // shown together (applyTileImages): one window repaint, not twelve
    }
  }
  if (!tileImages_.isEmpty() && !tileTimer_.isActive()) tileTimer_.start();
  if (savedChanged && controller_) {
    const ExplorerState& s = controller_->state();
    QStringList names;
    QList<QImage> thumbs;
    for (size_t i = 0; i < s.saved.size(); ++i) {
      names << QString::fromStdString(s.saved[i].name);
      thumbs << thumbnails_.find(thumbnails_.key(s.saved[i].latent));
      if (int(i) < gallery_->count() && !thumbs.back().isNull())
        gallery_->item(int(i))->setIcon(QIcon(QPixmap::fromImage(thumbs.back())));
    }
    interpolation_->setModels(names, thumbs);
  }
}

void MainWindow::applyTileImages() {
  tileTimer_.stop();
  for (auto it = tileImages_.constBegin(); it != tileImages_.constEnd(); ++it) {
    ArrowTile* tile = arrows_[size_t((it.key() - kArrowIdBase) / 2)];
    (it.key() % 2 == 0) ? tile->setNext(it.value()) : tile->setLast(it.value());
  }
  tileImages_.clear();
}

void MainWindow::onThumbBatchDone(size_t worker, quint64 generation) {
  applyTileImages();
  if (generation != thumbGenerations_[worker]) return;
  thumbGenerations_[worker] = 0;
  if (std::any_of(thumbGenerations_.begin(), thumbGenerations_.end(), [](uint64_t g) { return g != 0; }))
    return;
  thumbsPending_ = false;
  showThumbProgress();
  prefetchAhead();
  emit thumbnailsDone();
}

void MainWindow::prefetchAhead() {
  if (!options_.prefetch || !controller_ || tabs_->currentIndex() != kLatentTab) return;
  std::vector<std::vector<RenderJob>> shares(thumbThreads_.size());
  for (size_t t = 0; t < arrows_.size(); ++t) {
    RenderJob job;
    job.latent = steps_ahead(controller_->navigator(), arrows_[t]->move(), 2);
    job.prefetch = true;
    shares[t % shares.size()].push_back(std::move(job));
  }
  // Not counted as thumbnails (thumbGenerations_): the next request replaces what is still queued.
  for (size_t i = 0; i < shares.size(); ++i) thumbThreads_[i]->worker()->submit(std::move(shares[i]));
}

}  // namespace procspace::explorer
