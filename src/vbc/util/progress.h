// Progress reporting for long loops. On a terminal (stderr is a TTY) a live bar redrawn in place;
// otherwise (CI, log files) a plain line every `plain_interval_s` seconds and one at the end.
// Thread-safe: Advance() may be called from TBB workers.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>

#include "vbc/util/timer.h"

namespace vbc {

struct ProgressOptions {
  // Seconds between plain-text lines when not on a terminal; > 0.
  double plain_interval_s = 5.0;
  // Seconds between redraws of the live bar; > 0.
  double redraw_interval_s = 0.1;
  // Width of the bar in characters; >= 10.
  int bar_width = 30;
  // Print nothing at all (tests, --quiet).
  bool quiet = false;
  // Force the mode: -1 auto-detect from isatty(stderr), 0 plain lines, 1 live bar.
  int force_tty = -1;
};

class ProgressBar {
 public:
  ProgressBar(std::string label, int64_t total, ProgressOptions options = {});
  ~ProgressBar();  // Finishes the bar if Finish() was not called.
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void Advance(int64_t n = 1);
  void Finish();
  int64_t done() const { return done_.load(); }

  // The line that would be printed now (exposed for tests).
  std::string FormatLine() const;

 private:
  void MaybePrint(bool force);

  std::string label_;
  int64_t total_;
  ProgressOptions options_;
  bool tty_;
  std::atomic<int64_t> done_{0};
  std::atomic<bool> finished_{false};
  std::mutex print_mutex_;
  Timer timer_;
  double last_print_s_ = -1e9;
};

}  // namespace vbc
