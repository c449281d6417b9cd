#include "procspace/explorer/thumbnail_cache.hpp"

#include <gtest/gtest.h>

#include "common/test_vectors.hpp"

namespace procspace::explorer {
namespace {

QImage filled(QColor colour) {
  QImage image(4, 4, QImage::Format_RGB32);
  image.fill(colour);
  return image;
}

TEST(ThumbnailCache, KeysSayTheSizeAndThePointToFiveDecimals) {
  const ThumbnailCache cache(96);
  EXPECT_EQ(cache.key(vec3(0.5f, -1.0f, 0.0f)), "96:0.50000:-1.00000:0.00000");
  EXPECT_EQ(cache.key(vec3(0.1f, 0.2f, 0.3f)), cache.key(vec3(0.100001f, 0.2f, 0.3f)));
  EXPECT_NE(cache.key(vec3(0.1f, 0.2f, 0.3f)), cache.key(vec3(0.10002f, 0.2f, 0.3f)));
  EXPECT_NE(cache.key(vec3(0.1f, 0.2f, 0.3f)), ThumbnailCache(64).key(vec3(0.1f, 0.2f, 0.3f)));
}

TEST(ThumbnailCache, KeepsTheFirstImageOfAKey) {
  ThumbnailCache cache(96);
  const QString key = cache.key(vec3(0.0f, 0.0f, 0.0f));
  EXPECT_FALSE(cache.contains(key));
  EXPECT_TRUE(cache.find(key).isNull());
  cache.insert(key, filled(Qt::red));
  cache.insert(key, filled(Qt::blue));
  EXPECT_TRUE(cache.contains(key));
  EXPECT_EQ(cache.find(key).pixelColor(0, 0), QColor(Qt::red));
  EXPECT_EQ(cache.size(), 1);
  cache.clear();
  EXPECT_FALSE(cache.contains(key));
  EXPECT_EQ(cache.size(), 0);
}

TEST(ThumbnailCache, DropsTheOldestBeyondItsCapacity) {
  ThumbnailCache cache(96, 3);
  std::vector<QString> keys;
  for (int i = 0; i < 5; ++i) {
    keys.push_back(cache.key(vec3(float(i), 0.0f, 0.0f)));
    cache.insert(keys.back(), filled(QColor(i, 0, 0)));
    EXPECT_EQ(cache.size(), std::min(i + 1, 3));
  }
  EXPECT_FALSE(cache.contains(keys[0]));
  EXPECT_FALSE(cache.contains(keys[1]));
  for (int i = 2; i < 5; ++i) EXPECT_EQ(cache.find(keys[size_t(i)]).pixelColor(0, 0), QColor(i, 0, 0));
}

}  // namespace
}  // namespace procspace::explorer
