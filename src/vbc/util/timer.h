// Wall-clock timers for summaries (never for assertions in tests).
#pragma once

#include <chrono>

namespace vbc {

class Timer {
 public:
  Timer() : start_(Clock::now()) {}
  void Restart() { start_ = Clock::now(); }
  double ElapsedSeconds() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }
  double ElapsedMs() const { return 1e3 * ElapsedSeconds(); }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
};

// Adds the lifetime of the object to *accumulator_ms (per-stage timings in summaries).
class ScopedTimer {
 public:
  explicit ScopedTimer(double* accumulator_ms) : accumulator_ms_(accumulator_ms) {}
  ~ScopedTimer() { *accumulator_ms_ += timer_.ElapsedMs(); }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  double* accumulator_ms_;
  Timer timer_;
};

}  // namespace vbc
