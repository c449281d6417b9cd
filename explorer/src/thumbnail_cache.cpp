#include "procspace/explorer/thumbnail_cache.hpp"

namespace procspace::explorer {

ThumbnailCache::ThumbnailCache(int size, int capacity) : size_(size), capacity_(capacity) {}

QString ThumbnailCache::key(const Eigen::VectorXf& z) const {
  QString key = QString::number(size_);
  for (Eigen::Index i = 0; i < z.size(); ++i) key += ":" + QString::number(z[i], 'f', 5);
  return key;
}

void ThumbnailCache::insert(const QString& key, const QImage& image) {
  if (images_.contains(key)) return;
  images_.insert(key, image);
  order_ << key;
  while (order_.size() > capacity_) images_.remove(order_.takeFirst());
}

void ThumbnailCache::clear() {
  images_.clear();
  order_.clear();
}

}  // namespace procspace::explorer
