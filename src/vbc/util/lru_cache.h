// A thread-safe least-recently-used cache of immutable values, bounded by a cost budget (bytes,
// say), with single flight: when several threads ask for a missing key at once, one makes the value
// and the others wait for it instead of making it again.
//
//   LruCache<Key, SourceView> cache(256 << 20);
//   std::shared_ptr<const SourceView> v = cache.GetOrMake(key, [&] { return Load(key); },
//                                                         [](const SourceView& s) { return Bytes(s); });
//
// Values are handed out as shared_ptr<const Value>: an evicted value lives on while a caller holds
// it. A value that alone costs more than the budget is returned but not kept. When `make` throws,
// the exception reaches every waiting caller and nothing is cached, so a later call tries again.
// Key needs operator<.
#pragma once

#include <cstddef>
#include <functional>
#include <future>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <utility>

namespace vbc {

template <typename Key, typename Value>
class LruCache {
 public:
  using Ptr = std::shared_ptr<const Value>;

  // budget 0 keeps nothing (every call makes its value; concurrent calls still share one).
  explicit LruCache(size_t budget) : budget_(budget) {}
  LruCache(const LruCache&) = delete;
  LruCache& operator=(const LruCache&) = delete;

  // The cached value of `key`, or make() (called without the lock held) and cache it with the
  // cost cost_of(value).
  template <typename Make, typename CostOf>
  Ptr GetOrMake(const Key& key, Make&& make, CostOf&& cost_of) {
    std::promise<Ptr> promise;
    std::shared_future<Ptr> pending;
    {
      std::lock_guard lock(mutex_);
      if (auto hit = index_.find(key); hit != index_.end()) {
        order_.splice(order_.begin(), order_, hit->second);
        ++hits_;
        return hit->second->value;
      }
      if (auto flight = in_flight_.find(key); flight != in_flight_.end()) {
        ++hits_;
        pending = flight->second;
      } else {
        ++misses_;
        in_flight_.emplace(key, promise.get_future().share());
      }
    }
    if (pending.valid()) return pending.get();  // made by another thread (rethrows its exception)

    Ptr value;
    try {
      value = std::make_shared<const Value>(make());
    } catch (...) {
      std::lock_guard lock(mutex_);
      promise.set_exception(std::current_exception());
      in_flight_.erase(key);
      throw;
    }
    const size_t cost = cost_of(*value);
    std::lock_guard lock(mutex_);
    promise.set_value(value);
    in_flight_.erase(key);
    if (cost <= budget_) {
      order_.push_front({key, value, cost});
      index_[key] = order_.begin();
      used_ += cost;
      while (used_ > budget_) {
        used_ -= order_.back().cost;
        index_.erase(order_.back().key);
        order_.pop_back();
      }
    }
    return value;
  }

  size_t budget() const { return budget_; }
  size_t used() const {
    std::lock_guard lock(mutex_);
    return used_;
  }
  size_t size() const {
    std::lock_guard lock(mutex_);
    return order_.size();
  }
  // Calls answered from the cache (or from another thread's make), and calls that made a value.
  size_t hits() const {
    std::lock_guard lock(mutex_);
    return hits_;
  }
  size_t misses() const {
    std::lock_guard lock(mutex_);
    return misses_;
  }

 private:
  struct Entry {
    Key key;
    Ptr value;
    size_t cost;
  };
  const size_t budget_;
  mutable std::mutex mutex_;
  std::list<Entry> order_;  // most recently used first
  std::map<Key, typename std::list<Entry>::iterator> index_;
  std::map<Key, std::shared_future<Ptr>> in_flight_;
  size_t used_ = 0, hits_ = 0, misses_ = 0;
};

}  // namespace vbc
