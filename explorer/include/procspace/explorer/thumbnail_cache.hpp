// The explorer's thumbnail images by latent point: the arrows' next/last models and the saved models are
// rendered once and found again when the same point comes back. Oldest first out beyond the capacity.
#pragma once
#include <Eigen/Core>
#include <QHash>
#include <QImage>
#include <QString>
#include <QStringList>

namespace procspace::explorer {

class ThumbnailCache {
 public:
  static constexpr int kDefaultCapacity = 400;
  // Images of `size` x `size` px; at most `capacity` of them.
  explicit ThumbnailCache(int size, int capacity = kDefaultCapacity);

  // The key of z: the size and each coordinate to 5 decimals (points closer than that share an image).
  QString key(const Eigen::VectorXf& z) const;
  bool contains(const QString& key) const { return images_.contains(key); }
  QImage find(const QString& key) const { return images_.value(key); }  // null when absent
  // Keeps the first image of a key; drops the oldest keys beyond the capacity.
  void insert(const QString& key, const QImage& image);
  void clear();
  int size() const { return int(images_.size()); }
  int capacity() const { return capacity_; }

 private:
  int size_;
  int capacity_;
  QHash<QString, QImage> images_;
  QStringList order_;  // insertion order, oldest first
};

}  // namespace procspace::explorer
