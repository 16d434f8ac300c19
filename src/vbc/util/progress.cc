#include "vbc/util/progress.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace vbc {
namespace {

std::string FormatDuration(double seconds) {
  if (!(seconds >= 0) || seconds > 1e7) return "--:--";
  const int s = static_cast<int>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}:{:02d}:{:02d}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{:02d}:{:02d}", s / 60, s % 60);
}

}  // namespace

ProgressBar::ProgressBar(std::string label, int64_t total, ProgressOptions options)
    : label_(std::move(label)), total_(std::max<int64_t>(total, 0)), options_(options) {
  tty_ = options_.force_tty < 0 ? isatty(fileno(stderr)) != 0 : options_.force_tty == 1;
}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Advance(int64_t n) {
  done_.fetch_add(n);
  MaybePrint(false);
}

void ProgressBar::Finish() {
  if (finished_.exchange(true)) return;
  MaybePrint(true);
  if (tty_ && !options_.quiet) std::fputc('\n', stderr);
}

std::string ProgressBar::FormatLine() const {
  const int64_t done = std::min(done_.load(), total_);
  const double fraction = total_ > 0 ? static_cast<double>(done) / total_ : 1.0;
  const double elapsed = timer_.ElapsedSeconds();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double eta = rate > 0 ? (total_ - done) / rate : -1.0;
  std::string line = label_ + " ";
  if (tty_) {
    const int filled = static_cast<int>(fraction * options_.bar_width);
    line += "[" + std::string(filled, '#') + std::string(options_.bar_width - filled, '.') + "] ";
  }
  line += fmt::format("{}/{} ({:.0f}%) {:.1f}/s elapsed {} eta {}", done, total_, 100 * fraction,
                      rate, FormatDuration(elapsed), FormatDuration(eta));
  return line;
}

void ProgressBar::MaybePrint(bool force) {
  if (options_.quiet) return;
  const double now = timer_.ElapsedSeconds();
  const double interval = tty_ ? options_.redraw_interval_s : options_.plain_interval_s;
  if (!force && now - last_print_s_ < interval) return;
  std::unique_lock lock(print_mutex_, std::try_to_lock);
  if (!lock.owns_lock() && !force) return;
  if (!lock.owns_lock()) lock.lock();
  if (!force && now - last_print_s_ < interval) return;
  last_print_s_ = now;
  const std::string line = FormatLine();
  if (tty_) {
    std::fprintf(stderr, "\r%s\033[K", line.c_str());
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

}  // namespace vbc
