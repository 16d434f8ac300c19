// TBB helpers. Parallelize over items, tiles or frames; thread-local scratch via ThreadLocal.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <cstdint>
#include <memory>

namespace vbc {

// Calls body(begin, end) over [0, n) in chunks of at least `grain` items, in parallel.
template <typename Body>
void ParallelForRange(int64_t n, int64_t grain, const Body& body) {
  if (n <= 0) return;
  if (n <= grain) {
    body(int64_t{0}, n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, n, grain),
                    [&](const tbb::blocked_range<int64_t>& r) { body(r.begin(), r.end()); });
}

// Calls body(i) for every i in [0, n), in parallel.
template <typename Body>
void ParallelFor(int64_t n, const Body& body, int64_t grain = 1) {
  ParallelForRange(n, grain, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) body(i);
  });
}

// Per-thread scratch space, e.g. ThreadLocal<std::vector<float>> scratch; scratch.local().
template <typename T>
using ThreadLocal = tbb::enumerable_thread_specific<T>;

// Limits TBB to `threads` worker threads for the lifetime of the object (0 = all cores).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);

 private:
  std::unique_ptr<tbb::global_control> control_;
};

}  // namespace vbc
