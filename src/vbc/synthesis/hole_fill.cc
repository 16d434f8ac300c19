#include "vbc/synthesis/hole_fill.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "vbc/synthesis/color_transfer.h"
#include "vbc/synthesis/part_warp.h"

namespace vbc::synthesis {

void FillFromOtherCameras(const SynthContext& ctx, const TargetView& tv, const std::vector<SourceRef>& others,
                          const std::string& label, FrameCanvas* canvas) {
  const SynthOptions& opt = ctx.options;
  const int cams = std::min<int>(opt.body.fill_cameras, static_cast<int>(others.size()));
  const int enough = std::max(16, cv::countNonZero(tv.silhouette) / 500);
  for (int o = 0; o < cams; ++o) {
    cv::Mat holes = canvas->want & tv.silhouette & ~(canvas->valid);
    // A few scattered pixels are left to F_static: another camera costs a render and a warp.
    if (cv::countNonZero(holes) < enough) break;
    cv::Mat ring_area;
    cv::dilate(holes, ring_area, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(13, 13)));
    ring_area &= tv.silhouette;
    WarpOut warp = Warp(ctx, tv, *ctx.sources->Load(others[o]), ring_area);
    cv::Mat fill = warp.valid & holes;
    if (cv::countNonZero(fill) == 0) continue;
    if (opt.body.color_adjust) {
      const cv::Mat overlap = warp.valid & canvas->valid & ring_area;
      const ColorFitSummary fit = FitColorTransform(opt.color_fit, warp.bgr, canvas->acc, overlap);
      if (fit.fitted) fit.transform.ApplyInPlace(fill, &warp.bgr);
      Json j = fit.ToJson();
      j["source"] = fmt::format("{}:camera{}", label, others[o].camera);
      canvas->stats.color_fits.push_back(j);
    }
    warp.bgr.copyTo(canvas->acc, fill);
    warp.alpha.copyTo(canvas->alpha_warp, fill);
    canvas->valid.setTo(255, fill);
    canvas->stats.filled_by.push_back({fmt::format("{}:camera{}", label, others[o].camera), cv::countNonZero(fill)});
    if (!canvas->debug_sources.empty()) {
      const int hue = (o * 37 + 20) % 180;
      cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, 200, 220)), bgr;
      cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
      canvas->debug_sources.setTo(bgr.at<cv::Vec3b>(0, 0), fill);
    }
  }
}

}  // namespace vbc::synthesis
