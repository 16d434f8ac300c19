#include "vbc/synthesis/alternates.h"

#include <algorithm>
#include <cmath>

#include "vbc/synthesis/medoid.h"

namespace vbc::synthesis {

namespace {

// The debug source layer's colour of pixels the alternates filled.
const cv::Vec3b kAlternateDebugColour(235, 235, 235);

}  // namespace

cv::Vec3b CombineColours(const std::vector<cv::Vec3f>& colours, float inv_two_sigma_sq) {
  cv::Vec3f mean(0, 0, 0);
  if (colours.size() < 3) {
    for (const cv::Vec3f& c : colours) mean += c;
    mean /= static_cast<float>(colours.size());
  } else {
    const size_t medoid = MedoidIndex(colours.data(), static_cast<int>(colours.size()));
    float total = 0;
    for (const cv::Vec3f& c : colours) {
      const cv::Vec3f d = c - colours[medoid];
      const float w = std::exp(-d.dot(d) / 3.0f * inv_two_sigma_sq);
      mean += w * c;
      total += w;
    }
    mean /= total;
  }
  return cv::Vec3b(cv::saturate_cast<uint8_t>(mean[0]), cv::saturate_cast<uint8_t>(mean[1]),
                   cv::saturate_cast<uint8_t>(mean[2]));
}

void FuseAlternates(const TargetView& tv, const std::vector<WarpOut>& warps, const cv::Mat& matched,
                    const std::string& label, FrameCanvas* canvas) {
  const cv::Mat region = canvas->want & (tv.coverage > 0);
  const float inv_two_sigma_sq = 1.0f / (2.0f * kAlternateSigma * kAlternateSigma);
  std::vector<cv::Vec3f> colours;
  int averaged = 0, filled = 0;
  for (int y = tv.box.y; y < tv.box.y + tv.box.height; ++y) {
    const uint8_t* in = region.ptr<uint8_t>(y);
    const uint8_t* mt = matched.ptr<uint8_t>(y);
    uint8_t* va = canvas->valid.ptr<uint8_t>(y);
    uint8_t* al = canvas->alpha_warp.ptr<uint8_t>(y);
    cv::Vec3b* out = canvas->acc.ptr<cv::Vec3b>(y);
    for (int x = tv.box.x; x < tv.box.x + tv.box.width; ++x) {
      if (!in[x] || (va[x] && !mt[x])) continue;  // not wanted, or filled before the match (head)
      colours.clear();
      if (mt[x]) colours.emplace_back(out[x][0], out[x][1], out[x][2]);
      int first = -1;
      for (size_t k = 0; k < warps.size(); ++k) {
        if (!warps[k].valid.at<uint8_t>(y, x)) continue;
        const cv::Vec3b& c = warps[k].bgr.at<cv::Vec3b>(y, x);
        colours.emplace_back(c[0], c[1], c[2]);
        if (first < 0) first = static_cast<int>(k);
      }
      if (first < 0) continue;
      out[x] = CombineColours(colours, inv_two_sigma_sq);
      if (mt[x]) {
        ++averaged;
      } else {
        al[x] = warps[first].alpha.at<uint8_t>(y, x);
        va[x] = 255;
        ++filled;
        if (!canvas->debug_sources.empty()) canvas->debug_sources.at<cv::Vec3b>(y, x) = kAlternateDebugColour;
      }
    }
  }
  // The alpha band: outside the silhouette the match's warp shows its mask where it reaches
  // beyond its own mesh. What the mesh lacks (hair, loose cloth) shows so in every source; a
  // source's tracking error spills only in that source (fingers beside fingers). So alpha
  // there is the median of the match's and the alternates' warped masks (0 where an
  // alternate has no sample; two: their mean).
  std::vector<int> band;
  for (int y = tv.box.y; y < tv.box.y + tv.box.height; ++y) {
    const uint8_t* wa = canvas->want.ptr<uint8_t>(y);
    const uint8_t* si = tv.silhouette.ptr<uint8_t>(y);
    const uint8_t* mt = matched.ptr<uint8_t>(y);
    uint8_t* al = canvas->alpha_warp.ptr<uint8_t>(y);
    for (int x = tv.box.x; x < tv.box.x + tv.box.width; ++x) {
      if (!wa[x] || si[x] || !mt[x] || al[x] == 0) continue;
      band.assign(1, al[x]);
      for (const WarpOut& wv : warps) band.push_back(wv.valid.at<uint8_t>(y, x) ? wv.alpha.at<uint8_t>(y, x) : 0);
      std::sort(band.begin(), band.end());
      const size_t n = band.size();
      al[x] = static_cast<uint8_t>(n % 2 ? band[n / 2] : (band[n / 2 - 1] + band[n / 2] + 1) / 2);
    }
  }
  canvas->stats.alternate_pixels += averaged;
  canvas->stats.filled_by.push_back({label + ":alternates", filled});
}

}  // namespace vbc::synthesis
