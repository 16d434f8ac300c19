#include "vbc/util/parallel.h"

#include "vbc/util/exception.h"

namespace vbc {

ThreadLimit::ThreadLimit(int threads) {
  if (threads < 0) VBC_THROW_INPUT("--threads: {} is negative (expected 0 = all cores, or >= 1)", threads);
  if (threads > 0) {
    control_ = std::make_unique<tbb::global_control>(
        tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  }
}

}  // namespace vbc
