// The medoid of a few colours: the colour with the least summed Euclidean distance to the others
// (F_static's camera vote, the alternates' robust mean).
#pragma once

#include <limits>

#include <opencv2/core.hpp>

namespace vbc::synthesis {

// Index of the medoid of colours[0, n): the colour with the least summed Euclidean distance to
// the others; ties go to the first (F_static's vote: the better-ranked camera).
template <typename Colour>
int MedoidIndex(const Colour* colours, int n) {
  int pick = 0;
  double best = std::numeric_limits<double>::infinity();
  for (int a = 0; a < n; ++a) {
    double cost = 0;
    for (int c = 0; c < n; ++c) cost += cv::norm(cv::Vec3d(colours[a]) - cv::Vec3d(colours[c]));
    if (cost < best) best = cost, pick = a;
  }
  return pick;
}

}  // namespace vbc::synthesis
