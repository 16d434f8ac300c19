#include "vbc/util/progress.h"

#include <gtest/gtest.h>

#include "vbc/util/parallel.h"

namespace vbc {
namespace {

TEST(Progress, CountsFromManyThreads) {
  ProgressOptions options;
  options.quiet = true;
  ProgressBar bar("work", 10000, options);
  ParallelFor(10000, [&](int64_t) { bar.Advance(); });
  EXPECT_EQ(bar.done(), 10000);
  EXPECT_NE(bar.FormatLine().find("10000/10000 (100%)"), std::string::npos);
}

TEST(Progress, PlainLineHasNoBarAndTtyLineHasOne) {
  ProgressOptions plain;
  plain.quiet = true;
  plain.force_tty = 0;
  ProgressBar a("a", 4, plain);
  a.Advance(2);
  EXPECT_EQ(a.FormatLine().find('['), std::string::npos);
  EXPECT_NE(a.FormatLine().find("2/4 (50%)"), std::string::npos);
  ProgressOptions tty = plain;
  tty.force_tty = 1;
  ProgressBar b("b", 4, tty);
  b.Advance(2);
  EXPECT_NE(b.FormatLine().find("[###############..............."), std::string::npos);
}

}  // namespace
}  // namespace vbc
