// Helper of the report screenshot test (report_screenshot_test.sh):
//   report_test_tool make DIR         writes generated report inputs under DIR (report_test_util.h)
//   report_test_tool check-png FILE   exits 0 when FILE is a decodable image that is not blank
//                                     (its pixels are not all one colour), else 1 with the reason
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <string>

#include "vbc/report/report_test_util.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s make DIR | check-png FILE\n", argv[0]);
    return 2;
  }
  const std::string command = argv[1];
  try {
    if (command == "make") {
      vbc::testing::MakeReportFixture(argv[2], 12, {200, 150});
      return 0;
    }
    if (command == "check-png") {
      const cv::Mat image = cv::imread(argv[2], cv::IMREAD_COLOR);
      if (image.empty()) {
        std::fprintf(stderr, "check-png: %s: cannot decode\n", argv[2]);
        return 1;
      }
      cv::Mat grey;
      cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
      double lo = 0, hi = 0;
      cv::minMaxLoc(grey, &lo, &hi);
      cv::Scalar mean, stddev;
      cv::meanStdDev(grey, mean, stddev);
      std::printf("check-png: %s: %dx%d, grey %g..%g, stddev %.1f\n", argv[2], image.cols,
                  image.rows, lo, hi, stddev[0]);
      if (hi - lo < 32 || stddev[0] < 5) {
        std::fprintf(stderr, "check-png: %s looks blank\n", argv[2]);
        return 1;
      }
      return 0;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "report_test_tool: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "unknown command '%s'\n", command.c_str());
  return 2;
}
