// A small thread-safe least-recently-used cache, searched linearly (tens of entries): an external model's
// last meshes by params, and the explorer's meshes shared by its workers.
#pragma once
#include <cstddef>
#include <list>
#include <mutex>
#include <optional>
#include <utility>

namespace procspace {

template <typename Key, typename Value>
class LruCache {
 public:
  explicit LruCache(size_t capacity) : capacity_(capacity) {}

  // The value of key (now the most recent), or nothing.
  std::optional<Value> find(const Key& key) {
    std::lock_guard lock(mutex_);
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      if (it->first != key) continue;
      entries_.splice(entries_.begin(), entries_, it);
      return it->second;
    }
    return std::nullopt;
  }
  // Adds or replaces the value of key; the least recent entry goes when the cache is full.
  void add(const Key& key, Value value) {
    std::lock_guard lock(mutex_);
    entries_.remove_if([&](const auto& e) { return e.first == key; });
    entries_.emplace_front(key, std::move(value));
    if (entries_.size() > capacity_) entries_.pop_back();
  }
  size_t size() const {
    std::lock_guard lock(mutex_);
    return entries_.size();
  }
  void clear() {
    std::lock_guard lock(mutex_);
    entries_.clear();
  }

 private:
  size_t capacity_;
  mutable std::mutex mutex_;
  std::list<std::pair<Key, Value>> entries_;
};

}  // namespace procspace
