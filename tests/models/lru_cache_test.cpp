// LruCache: a find makes the entry the most recent, an add replaces the value of its key, and the least
// recent entry goes beyond the capacity.
#include "procspace/models/lru_cache.hpp"

#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

namespace procspace {
namespace {

TEST(LruCache, DropsTheLeastRecentlyUsedBeyondItsCapacity) {
  LruCache<std::vector<double>, std::string> cache(2);
  cache.add({1.0}, "one");
  cache.add({2.0}, "two");
  EXPECT_EQ(cache.find({1.0}), "one");  // now the most recent: {2} goes next
  cache.add({3.0}, "three");
  EXPECT_EQ(cache.size(), 2u);
  EXPECT_FALSE(cache.find({2.0}).has_value());
  EXPECT_EQ(cache.find({1.0}), "one");
  EXPECT_EQ(cache.find({3.0}), "three");
  cache.add({3.0}, "THREE");
  EXPECT_EQ(cache.size(), 2u);
  EXPECT_EQ(cache.find({3.0}), "THREE");
  cache.clear();
  EXPECT_EQ(cache.size(), 0u);
  EXPECT_FALSE(cache.find({1.0}).has_value());
}

TEST(LruCache, ThreadsAddAndFindAtOnce) {
  LruCache<int, int> cache(8);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&cache, t] {
      for (int i = 0; i < 1000; ++i) {
        cache.add(t * 1000 + i, i);
        const std::optional<int> hit = cache.find(t * 1000 + i);
        if (hit) {
          EXPECT_EQ(*hit, i);
        }
      }
    });
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(cache.size(), 8u);
}

}  // namespace
}  // namespace procspace
