// Image and video metrics that compare a synthesized result with the studio's ground truth
// (DESIGN.md §7), measured on the actor region only.
//
// Conventions, stated once:
//  - Colour images are 8-bit, 3 channels (CV_8UC3, OpenCV's BGR order); metrics are in 8-bit units.
//  - Masks and regions are CV_8UC1, 0 = outside, 255 = inside (anything > 0 counts as inside).
//  - The actor region of a frame is the union of the result's and the truth's foreground masks,
//    dilated by a disk (OpenCV elliptic structuring element of diameter 2r + 1, r =
//    `region_dilation_px`), so that a result that misses part of the actor or draws outside it is
//    measured there too.
//  - The temporal metrics of the pair (t, t+1) use the union of the regions of t and t+1.
//
// Metrics:
//  - PSNR = 10 log10(255² / MSE), MSE over region pixels and all 3 channels. Identical images (MSE
//    = 0) have no finite PSNR: the value reported is `psnr_cap_db` and `capped` is set; any PSNR
//    above the cap is clamped to it the same way.
//  - SSIM: Wang, Bovik, Sheikh, Simoncelli 2004, "Image quality assessment: from error visibility to
//    structural similarity", with their constants K1 = 0.01, K2 = 0.03, L = 255 and an 11×11
//    Gaussian window of σ = 1.5. Local statistics are computed over the whole image (windows reach
//    outside the region, borders reflect as OpenCV's BORDER_REFLECT_101), the SSIM map is then
//    averaged over region pixels. On luma (BT.601 Y, not rounded) by default, or the mean of the
//    three per-channel SSIMs.
//  - tOF (temporal optical-flow difference): mean over region pixels of the end-point difference
//    |flow_result(t→t+1) − flow_truth(t→t+1)| in pixels, flows by DIS (Kroeger et al. 2016,
//    cv::DISOpticalFlow, preset MEDIUM by default) on the grayscale frames.
//  - tDE (temporal difference error, flicker): mean over region pixels and channels of
//    |(R_{t+1} − R_t) − (G_{t+1} − G_t)| in 8-bit units.
//  - tDE by zone (where the flicker is): the region of the pair split by the truth's masks of t and
//    t+1 into four zones, and tDE's sum over each zone divided by the region's pixels, so that the
//    four parts add up to tDE:
//      interior    the actor in both frames, farther than `zone_rim_px` from the mask's edge in
//                  both (texture and shading that move with the surface);
//      rim         the actor in both frames, within `zone_rim_px` of the edge in either;
//      swept       the actor in one of the two frames only: pixels the silhouette moved over,
//                  whose tDE is the actor's colour error in the frame that covers them;
//      background  the actor in neither (shadows, spill, the dilation band).
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <string>
#include <vector>

namespace vbc {

// Which image SSIM is computed on.
enum class SsimChannels {
  kLuma,       // BT.601 luma Y = 0.299 R + 0.587 G + 0.114 B (the usual choice for video).
  kRgbMean,    // Mean of the SSIMs of the three colour channels.
};
std::string ToString(SsimChannels channels);
// Throws InputError listing the accepted names ("luma", "rgb-mean").
SsimChannels SsimChannelsFromString(const std::string& name);

// DIS optical flow quality preset (cv::DISOpticalFlow::PRESET_*).
enum class FlowPreset { kUltrafast, kFast, kMedium };
std::string ToString(FlowPreset preset);
// Throws InputError listing the accepted names ("ultrafast", "fast", "medium").
FlowPreset FlowPresetFromString(const std::string& name);

struct MetricsOptions {
  // Radius in pixels of the disk the union of masks is dilated by (DESIGN.md §7: "a few pixels");
  // >= 0.
  int region_dilation_px = 3;
  // PSNR reported for identical images (and the ceiling for all PSNRs), dB; > 0.
  double psnr_cap_db = 100.0;
  // Image SSIM is computed on.
  SsimChannels ssim_channels = SsimChannels::kLuma;
  // Side of the SSIM Gaussian window, pixels (Wang et al. 2004: 11); odd, >= 3.
  int ssim_window = 11;
  // Standard deviation of the SSIM Gaussian window, pixels (Wang et al. 2004: 1.5); > 0.
  double ssim_sigma = 1.5;
  // DIS optical flow preset used for tOF.
  FlowPreset flow_preset = FlowPreset::kMedium;
  // Width of the rim zone of tDE by zone, pixels inside the truth mask's edge; >= 1.
  int zone_rim_px = 2;

  // Throws InputError naming the field, its value and the rule it breaks.
  void Check() const;
};

// PSNR of one frame.
struct PsnrValue {
  double db = 0;        // min(10 log10(255² / mse), psnr_cap_db).
  double mse = 0;       // Mean squared error over region pixels × 3 channels, 8-bit units².
  bool capped = false;  // True when db is the cap (identical images or PSNR above the cap).
};

// Union of the two masks dilated by options.region_dilation_px. Both CV_8UC1 of the same size.
cv::Mat ActorRegion(const MetricsOptions& options, const cv::Mat& result_mask,
                    const cv::Mat& truth_mask);

// Number of pixels inside a region (CV_8UC1, > 0 = inside).
int64_t RegionPixelCount(const cv::Mat& region);

// PSNR over the region; the region must not be empty.
PsnrValue ComputePsnr(const MetricsOptions& options, const cv::Mat& result, const cv::Mat& truth,
                      const cv::Mat& region);
// Plain per-pixel loop, the reference for ComputePsnr.
PsnrValue ComputePsnrReference(const MetricsOptions& options, const cv::Mat& result,
                               const cv::Mat& truth, const cv::Mat& region);

// SSIM averaged over the region (cv::GaussianBlur on double images); the region must not be empty.
double ComputeSsim(const MetricsOptions& options, const cv::Mat& result, const cv::Mat& truth,
                   const cv::Mat& region);
// SSIM averaged over each of the regions, from one SSIM map; no region may be empty.
std::vector<double> ComputeSsimOverRegions(const MetricsOptions& options, const cv::Mat& result,
                                           const cv::Mat& truth, const std::vector<cv::Mat>& regions);
// Direct windowed sums per region pixel in double precision, the reference for ComputeSsim.
double ComputeSsimReference(const MetricsOptions& options, const cv::Mat& result,
                            const cv::Mat& truth, const cv::Mat& region);

// Dense DIS flow from `from` to `to` (CV_8UC3 each) → CV_32FC2, pixels.
cv::Mat ComputeFlow(const MetricsOptions& options, const cv::Mat& from, const cv::Mat& to);

// tOF from precomputed flows (CV_32FC2 each) over the region; the region must not be empty.
double ComputeTofFromFlows(const cv::Mat& result_flow, const cv::Mat& truth_flow,
                           const cv::Mat& region);
// tOF of the pair (t, t+1): flows of both sequences, then ComputeTofFromFlows.
double ComputeTof(const MetricsOptions& options, const cv::Mat& result_t, const cv::Mat& result_t1,
                  const cv::Mat& truth_t, const cv::Mat& truth_t1, const cv::Mat& region);

// tDE of the pair (t, t+1) over the region; the region must not be empty.
double ComputeTde(const cv::Mat& result_t, const cv::Mat& result_t1, const cv::Mat& truth_t,
                  const cv::Mat& truth_t1, const cv::Mat& region);

// The zones of tDE by zone, in this order.
enum class TdeZone { kInterior, kRim, kSwept, kBackground };
inline constexpr int kNumTdeZones = 4;
// "interior", "rim", "swept", "background".
const char* ToString(TdeZone zone);

// tDE of the pair (t, t+1) split by zone (see the top of this file). `truth_mask_t` and
// `truth_mask_t1`: the truth's foreground masks (CV_8UC1, > 0 = actor); the region must not be
// empty. `tde[z]` is zone z's share of tDE (the four add up to ComputeTde's value, up to rounding),
// `share[z]` the zone's share of the region's pixels (they add up to 1).
struct TdeZones {
  std::array<double, kNumTdeZones> tde{};
  std::array<double, kNumTdeZones> share{};
  // Every part and share NaN: a frame pair without tDE.
  static TdeZones Undefined();
};
TdeZones ComputeTdeZones(const MetricsOptions& options, const cv::Mat& result_t, const cv::Mat& result_t1,
                         const cv::Mat& truth_t, const cv::Mat& truth_t1, const cv::Mat& truth_mask_t,
                         const cv::Mat& truth_mask_t1, const cv::Mat& region);

}  // namespace vbc
