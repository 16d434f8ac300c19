#include "vbc/util/lru_cache.h"

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace vbc {
namespace {

using Cache = LruCache<int, std::string>;
size_t Length(const std::string& s) { return s.size(); }

TEST(LruCache, MakesAValueOnceAndHandsOutTheSameOne) {
  Cache cache(100);
  int made = 0;
  auto make = [&] { ++made; return std::string("abcd"); };
  const Cache::Ptr a = cache.GetOrMake(7, make, Length);
  const Cache::Ptr b = cache.GetOrMake(7, make, Length);
  EXPECT_EQ(made, 1);
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(*a, "abcd");
  EXPECT_EQ(cache.used(), 4u);
  EXPECT_EQ(cache.hits(), 1u);
  EXPECT_EQ(cache.misses(), 1u);
}

TEST(LruCache, EvictsTheLeastRecentlyUsedWhenOverBudget) {
  Cache cache(10);
  std::vector<int> made;
  auto get = [&](int key) {
    return cache.GetOrMake(key, [&] { made.push_back(key); return std::string(4, 'x'); }, Length);
  };
  get(1), get(2);  // 8 of 10
  get(1);          // 1 is now the most recent
  get(3);          // 12 > 10: evicts 2, the least recently used
  EXPECT_EQ(cache.size(), 2u);
  EXPECT_EQ(cache.used(), 8u);
  get(1), get(3);
  EXPECT_EQ(made, (std::vector<int>{1, 2, 3}));
  get(2);  // made again
  EXPECT_EQ(made, (std::vector<int>{1, 2, 3, 2}));
}

TEST(LruCache, AValueOverTheBudgetIsReturnedButNotKept) {
  Cache cache(3);
  int made = 0;
  auto make = [&] { ++made; return std::string("toolong"); };
  EXPECT_EQ(*cache.GetOrMake(1, make, Length), "toolong");
  EXPECT_EQ(*cache.GetOrMake(1, make, Length), "toolong");
  EXPECT_EQ(made, 2);
  EXPECT_EQ(cache.size(), 0u);
  EXPECT_EQ(cache.used(), 0u);

  Cache none(0);  // a zero budget keeps nothing
  none.GetOrMake(1, make, Length);
  EXPECT_EQ(none.size(), 0u);
}

TEST(LruCache, AFailedMakeIsNotCachedAndIsTriedAgain) {
  Cache cache(100);
  int calls = 0;
  auto failing = [&]() -> std::string { ++calls; throw std::runtime_error("missing file"); };
  EXPECT_THROW(cache.GetOrMake(1, failing, Length), std::runtime_error);
  EXPECT_THROW(cache.GetOrMake(1, failing, Length), std::runtime_error);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(*cache.GetOrMake(1, [] { return std::string("ok"); }, Length), "ok");
  EXPECT_EQ(cache.size(), 1u);
}

TEST(LruCache, ThreadsAskingForOneKeyShareOneValue) {
  Cache cache(100);
  std::atomic<int> made = 0;
  std::vector<Cache::Ptr> got(8);
  std::vector<std::thread> threads;
  for (size_t i = 0; i < got.size(); ++i) {
    threads.emplace_back([&, i] {
      got[i] = cache.GetOrMake(5, [&] {
        ++made;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));  // let the others arrive
        return std::string("v");
      }, Length);
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(made.load(), 1);
  for (const Cache::Ptr& p : got) EXPECT_EQ(p.get(), got[0].get());
  EXPECT_EQ(cache.hits() + cache.misses(), got.size());
}

}  // namespace
}  // namespace vbc
