#include "vbc/eval/metrics.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "vbc/util/exception.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace {

// Wang et al. 2004, §III-C: C1 = (K1 L)², C2 = (K2 L)², K1 = 0.01, K2 = 0.03, L = 255.
constexpr double kSsimC1 = (0.01 * 255.0) * (0.01 * 255.0);
constexpr double kSsimC2 = (0.03 * 255.0) * (0.03 * 255.0);
// BT.601 luma weights, in OpenCV's BGR channel order.
constexpr std::array<double, 3> kLumaBgr = {0.114, 0.587, 0.299};

void CheckSameColourImages(const cv::Mat& a, const cv::Mat& b, const cv::Mat& region) {
  VBC_CHECK_EQ(a.type(), CV_8UC3);
  VBC_CHECK_EQ(b.type(), CV_8UC3);
  VBC_CHECK_EQ(region.type(), CV_8UC1);
  VBC_CHECK(a.size() == b.size());
  VBC_CHECK(a.size() == region.size());
}

double PsnrFromMse(double mse) { return 10.0 * std::log10(255.0 * 255.0 / mse); }

PsnrValue MakePsnr(const MetricsOptions& options, double mse) {
  PsnrValue value;
  value.mse = mse;
  const double db = mse > 0 ? PsnrFromMse(mse) : options.psnr_cap_db;
  value.capped = !(db < options.psnr_cap_db);
  value.db = value.capped ? options.psnr_cap_db : db;
  return value;
}

double SsimFromMoments(double mu_x, double mu_y, double xx, double yy, double xy) {
  const double var_x = xx - mu_x * mu_x;
  const double var_y = yy - mu_y * mu_y;
  const double cov = xy - mu_x * mu_y;
  return ((2 * mu_x * mu_y + kSsimC1) * (2 * cov + kSsimC2)) /
         ((mu_x * mu_x + mu_y * mu_y + kSsimC1) * (var_x + var_y + kSsimC2));
}

// The single-channel double images SSIM is computed on: luma, or the three channels.
std::vector<cv::Mat> SsimPlanes(const MetricsOptions& options, const cv::Mat& image) {
  cv::Mat image_d;
  image.convertTo(image_d, CV_64FC3);
  std::vector<cv::Mat> planes;
  cv::split(image_d, planes);
  if (options.ssim_channels == SsimChannels::kRgbMean) return planes;
  cv::Mat luma = kLumaBgr[0] * planes[0] + kLumaBgr[1] * planes[1] + kLumaBgr[2] * planes[2];
  return {luma};
}

cv::Mat SsimKernel(const MetricsOptions& options) {
  return cv::getGaussianKernel(options.ssim_window, options.ssim_sigma, CV_64F);
}

// Mean SSIM over each region of one plane pair, with separable Gaussian filtering.
std::vector<double> PlaneSsim(const cv::Mat& kernel, const cv::Mat& x, const cv::Mat& y,
                              const std::vector<cv::Mat>& regions) {
  auto blur = [&](const cv::Mat& in) {
    cv::Mat out;
    cv::sepFilter2D(in, out, CV_64F, kernel, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    return out;
  };
  const cv::Mat mu_x = blur(x), mu_y = blur(y);
  const cv::Mat xx = blur(x.mul(x)), yy = blur(y.mul(y)), xy = blur(x.mul(y));
  std::vector<double> means;
  for (const cv::Mat& region : regions) {
    double sum = 0;
    int64_t count = 0;
    for (int r = 0; r < x.rows; ++r) {
      const uint8_t* in = region.ptr<uint8_t>(r);
      const double* mx = mu_x.ptr<double>(r);
      const double* my = mu_y.ptr<double>(r);
      const double* pxx = xx.ptr<double>(r);
      const double* pyy = yy.ptr<double>(r);
      const double* pxy = xy.ptr<double>(r);
      for (int c = 0; c < x.cols; ++c) {
        if (!in[c]) continue;
        sum += SsimFromMoments(mx[c], my[c], pxx[c], pyy[c], pxy[c]);
        ++count;
      }
    }
    VBC_CHECK(count > 0);
    means.push_back(sum / static_cast<double>(count));
  }
  return means;
}

}  // namespace

std::string ToString(SsimChannels channels) {
  switch (channels) {
    case SsimChannels::kLuma: return "luma";
    case SsimChannels::kRgbMean: return "rgb-mean";
  }
  return "?";
}

SsimChannels SsimChannelsFromString(const std::string& name) {
  for (SsimChannels c : {SsimChannels::kLuma, SsimChannels::kRgbMean}) {
    if (ToLower(name) == ToString(c)) return c;
  }
  VBC_THROW_INPUT("unknown SSIM channel mode '{}' (accepted: luma, rgb-mean)", name);
}

std::string ToString(FlowPreset preset) {
  switch (preset) {
    case FlowPreset::kUltrafast: return "ultrafast";
    case FlowPreset::kFast: return "fast";
    case FlowPreset::kMedium: return "medium";
  }
  return "?";
}

FlowPreset FlowPresetFromString(const std::string& name) {
  for (FlowPreset p : {FlowPreset::kUltrafast, FlowPreset::kFast, FlowPreset::kMedium}) {
    if (ToLower(name) == ToString(p)) return p;
  }
  VBC_THROW_INPUT("unknown optical flow preset '{}' (accepted: ultrafast, fast, medium)", name);
}

void MetricsOptions::Check() const {
  if (region_dilation_px < 0) {
    VBC_THROW_INPUT("region_dilation_px = {}: must be >= 0", region_dilation_px);
  }
  if (!(psnr_cap_db > 0) || !std::isfinite(psnr_cap_db)) {
    VBC_THROW_INPUT("psnr_cap_db = {}: must be finite and > 0", psnr_cap_db);
  }
  if (ssim_window < 3 || ssim_window % 2 == 0) {
    VBC_THROW_INPUT("ssim_window = {}: must be odd and >= 3", ssim_window);
  }
  if (!(ssim_sigma > 0) || !std::isfinite(ssim_sigma)) {
    VBC_THROW_INPUT("ssim_sigma = {}: must be finite and > 0", ssim_sigma);
  }
  if (zone_rim_px < 1) VBC_THROW_INPUT("zone_rim_px = {}: must be >= 1", zone_rim_px);
}

cv::Mat ActorRegion(const MetricsOptions& options, const cv::Mat& result_mask,
                    const cv::Mat& truth_mask) {
  VBC_CHECK_EQ(result_mask.type(), CV_8UC1);
  VBC_CHECK_EQ(truth_mask.type(), CV_8UC1);
  VBC_CHECK(result_mask.size() == truth_mask.size());
  cv::Mat region = (result_mask > 0) | (truth_mask > 0);
  if (options.region_dilation_px > 0) {
    const int d = 2 * options.region_dilation_px + 1;
    cv::dilate(region, region, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(d, d)),
               cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  return region;
}

int64_t RegionPixelCount(const cv::Mat& region) { return cv::countNonZero(region); }

PsnrValue ComputePsnr(const MetricsOptions& options, const cv::Mat& result, const cv::Mat& truth,
                      const cv::Mat& region) {
  CheckSameColourImages(result, truth, region);
  VBC_CHECK(cv::countNonZero(region) > 0);
  // Squared differences as float (exact: at most 255² = 65025), then per-channel masked means.
  cv::Mat diff;
  cv::absdiff(result, truth, diff);
  diff.convertTo(diff, CV_32FC3);
  const cv::Scalar channel_mse = cv::mean(diff.mul(diff), region);
  return MakePsnr(options, (channel_mse[0] + channel_mse[1] + channel_mse[2]) / 3.0);
}

PsnrValue ComputePsnrReference(const MetricsOptions& options, const cv::Mat& result,
                               const cv::Mat& truth, const cv::Mat& region) {
  CheckSameColourImages(result, truth, region);
  int64_t sum_sq = 0, count = 0;
  for (int r = 0; r < result.rows; ++r) {
    for (int c = 0; c < result.cols; ++c) {
      if (!region.at<uint8_t>(r, c)) continue;
      const cv::Vec3b a = result.at<cv::Vec3b>(r, c), b = truth.at<cv::Vec3b>(r, c);
      for (int k = 0; k < 3; ++k) {
        const int d = int{a[k]} - int{b[k]};
        sum_sq += d * d;
      }
      count += 3;
    }
  }
  VBC_CHECK(count > 0);
  return MakePsnr(options, static_cast<double>(sum_sq) / static_cast<double>(count));
}

double ComputeSsim(const MetricsOptions& options, const cv::Mat& result, const cv::Mat& truth,
                   const cv::Mat& region) {
  return ComputeSsimOverRegions(options, result, truth, {region}).front();
}

std::vector<double> ComputeSsimOverRegions(const MetricsOptions& options, const cv::Mat& result,
                                           const cv::Mat& truth, const std::vector<cv::Mat>& regions) {
  for (const cv::Mat& region : regions) CheckSameColourImages(result, truth, region);
  const cv::Mat kernel = SsimKernel(options);
  const std::vector<cv::Mat> x = SsimPlanes(options, result), y = SsimPlanes(options, truth);
  std::vector<double> sum(regions.size(), 0.0);
  for (size_t k = 0; k < x.size(); ++k) {
    const std::vector<double> plane = PlaneSsim(kernel, x[k], y[k], regions);
    for (size_t i = 0; i < regions.size(); ++i) sum[i] += plane[i];
  }
  for (double& s : sum) s /= static_cast<double>(x.size());
  return sum;
}

double ComputeSsimReference(const MetricsOptions& options, const cv::Mat& result,
                            const cv::Mat& truth, const cv::Mat& region) {
  CheckSameColourImages(result, truth, region);
  const cv::Mat kernel = SsimKernel(options);
  const int half = options.ssim_window / 2;
  const bool luma = options.ssim_channels == SsimChannels::kLuma;
  const int planes = luma ? 1 : 3;
  // Value of plane k of an image at (r, c).
  auto value = [&](const cv::Mat& image, int r, int c, int k) {
    const cv::Vec3b p = image.at<cv::Vec3b>(r, c);
    if (!luma) return static_cast<double>(p[k]);
    return kLumaBgr[0] * p[0] + kLumaBgr[1] * p[1] + kLumaBgr[2] * p[2];
  };
  double sum = 0;
  int64_t count = 0;
  for (int k = 0; k < planes; ++k) {
    for (int r = 0; r < result.rows; ++r) {
      for (int c = 0; c < result.cols; ++c) {
        if (!region.at<uint8_t>(r, c)) continue;
        // Gaussian-weighted moments over the window, borders reflected (BORDER_REFLECT_101).
        double mu_x = 0, mu_y = 0, xx = 0, yy = 0, xy = 0;
        for (int i = -half; i <= half; ++i) {
          const int rr = cv::borderInterpolate(r + i, result.rows, cv::BORDER_REFLECT_101);
          for (int j = -half; j <= half; ++j) {
            const int cc = cv::borderInterpolate(c + j, result.cols, cv::BORDER_REFLECT_101);
            const double w = kernel.at<double>(i + half) * kernel.at<double>(j + half);
            const double a = value(result, rr, cc, k), b = value(truth, rr, cc, k);
            mu_x += w * a;
            mu_y += w * b;
            xx += w * a * a;
            yy += w * b * b;
            xy += w * a * b;
          }
        }
        sum += SsimFromMoments(mu_x, mu_y, xx, yy, xy);
        ++count;
      }
    }
  }
  VBC_CHECK(count > 0);
  return sum / static_cast<double>(count);
}

cv::Mat ComputeFlow(const MetricsOptions& options, const cv::Mat& from, const cv::Mat& to) {
  VBC_CHECK_EQ(from.type(), CV_8UC3);
  VBC_CHECK_EQ(to.type(), CV_8UC3);
  VBC_CHECK(from.size() == to.size());
  int preset = cv::DISOpticalFlow::PRESET_MEDIUM;
  if (options.flow_preset == FlowPreset::kFast) preset = cv::DISOpticalFlow::PRESET_FAST;
  if (options.flow_preset == FlowPreset::kUltrafast) preset = cv::DISOpticalFlow::PRESET_ULTRAFAST;
  cv::Mat gray_from, gray_to, flow;
  cv::cvtColor(from, gray_from, cv::COLOR_BGR2GRAY);
  cv::cvtColor(to, gray_to, cv::COLOR_BGR2GRAY);
  // One instance per call: DIS keeps scratch buffers, so instances must not be shared by threads.
  cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(preset);
  dis->calc(gray_from, gray_to, flow);
  return flow;
}

double ComputeTofFromFlows(const cv::Mat& result_flow, const cv::Mat& truth_flow,
                           const cv::Mat& region) {
  VBC_CHECK_EQ(result_flow.type(), CV_32FC2);
  VBC_CHECK_EQ(truth_flow.type(), CV_32FC2);
  VBC_CHECK(result_flow.size() == truth_flow.size());
  VBC_CHECK(result_flow.size() == region.size());
  double sum = 0;
  int64_t count = 0;
  for (int r = 0; r < region.rows; ++r) {
    const uint8_t* in = region.ptr<uint8_t>(r);
    const cv::Vec2f* fr = result_flow.ptr<cv::Vec2f>(r);
    const cv::Vec2f* fg = truth_flow.ptr<cv::Vec2f>(r);
    for (int c = 0; c < region.cols; ++c) {
      if (!in[c]) continue;
      const double dx = double{fr[c][0]} - fg[c][0], dy = double{fr[c][1]} - fg[c][1];
      sum += std::sqrt(dx * dx + dy * dy);
      ++count;
    }
  }
  VBC_CHECK(count > 0);
  return sum / static_cast<double>(count);
}

double ComputeTof(const MetricsOptions& options, const cv::Mat& result_t, const cv::Mat& result_t1,
                  const cv::Mat& truth_t, const cv::Mat& truth_t1, const cv::Mat& region) {
  return ComputeTofFromFlows(ComputeFlow(options, result_t, result_t1),
                             ComputeFlow(options, truth_t, truth_t1), region);
}

namespace {
// Sum over the 3 channels of pixel c of |(R_{t+1} - R_t) - (G_{t+1} - G_t)|, rows given.
int PixelTdeSum(const uint8_t* r0, const uint8_t* r1, const uint8_t* g0, const uint8_t* g1, int c) {
  int sum = 0;
  for (int k = 3 * c; k < 3 * c + 3; ++k) sum += std::abs((int{r1[k]} - int{r0[k]}) - (int{g1[k]} - int{g0[k]}));
  return sum;
}
}  // namespace

double ComputeTde(const cv::Mat& result_t, const cv::Mat& result_t1, const cv::Mat& truth_t,
                  const cv::Mat& truth_t1, const cv::Mat& region) {
  CheckSameColourImages(result_t, truth_t, region);
  CheckSameColourImages(result_t1, truth_t1, region);
  int64_t sum = 0, count = 0;
  for (int r = 0; r < region.rows; ++r) {
    const uint8_t* in = region.ptr<uint8_t>(r);
    const uint8_t* r0 = result_t.ptr<uint8_t>(r);
    const uint8_t* r1 = result_t1.ptr<uint8_t>(r);
    const uint8_t* g0 = truth_t.ptr<uint8_t>(r);
    const uint8_t* g1 = truth_t1.ptr<uint8_t>(r);
    for (int c = 0; c < region.cols; ++c) {
      if (!in[c]) continue;
      sum += PixelTdeSum(r0, r1, g0, g1, c);
      count += 3;
    }
  }
  VBC_CHECK(count > 0);
  return static_cast<double>(sum) / static_cast<double>(count);
}

const char* ToString(TdeZone zone) {
  switch (zone) {
    case TdeZone::kInterior: return "interior";
    case TdeZone::kRim: return "rim";
    case TdeZone::kSwept: return "swept";
    case TdeZone::kBackground: return "background";
  }
  return "?";
}

TdeZones TdeZones::Undefined() {
  TdeZones zones;
  zones.tde.fill(std::numeric_limits<double>::quiet_NaN());
  zones.share.fill(std::numeric_limits<double>::quiet_NaN());
  return zones;
}

TdeZones ComputeTdeZones(const MetricsOptions& options, const cv::Mat& result_t, const cv::Mat& result_t1,
                         const cv::Mat& truth_t, const cv::Mat& truth_t1, const cv::Mat& truth_mask_t,
                         const cv::Mat& truth_mask_t1, const cv::Mat& region) {
  CheckSameColourImages(result_t, truth_t, region);
  CheckSameColourImages(result_t1, truth_t1, region);
  VBC_CHECK(truth_mask_t.type() == CV_8UC1 && truth_mask_t.size() == region.size());
  VBC_CHECK(truth_mask_t1.type() == CV_8UC1 && truth_mask_t1.size() == region.size());
  // The actor in both frames, eroded by the rim's width in each (pixels beyond the image count
  // as actor, so the image border is no edge).
  const cv::Mat both = (truth_mask_t > 0) & (truth_mask_t1 > 0);
  const int d = 2 * options.zone_rim_px + 1;
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(d, d));
  cv::Mat inner_t, inner_t1;
  cv::erode(truth_mask_t > 0, inner_t, disc, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(255));
  cv::erode(truth_mask_t1 > 0, inner_t1, disc, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(255));
  const cv::Mat interior = inner_t & inner_t1;
  std::array<int64_t, kNumTdeZones> sum{}, count{};
  int64_t total = 0;
  for (int r = 0; r < region.rows; ++r) {
    const uint8_t* in = region.ptr<uint8_t>(r);
    const uint8_t* i0 = interior.ptr<uint8_t>(r);
    const uint8_t* b0 = both.ptr<uint8_t>(r);
    const uint8_t* m0 = truth_mask_t.ptr<uint8_t>(r);
    const uint8_t* m1 = truth_mask_t1.ptr<uint8_t>(r);
    const uint8_t* r0 = result_t.ptr<uint8_t>(r);
    const uint8_t* r1 = result_t1.ptr<uint8_t>(r);
    const uint8_t* g0 = truth_t.ptr<uint8_t>(r);
    const uint8_t* g1 = truth_t1.ptr<uint8_t>(r);
    for (int c = 0; c < region.cols; ++c) {
      if (!in[c]) continue;
      const TdeZone zone = i0[c] ? TdeZone::kInterior
                           : b0[c] ? TdeZone::kRim
                           : (m0[c] > 0) != (m1[c] > 0) ? TdeZone::kSwept
                                                        : TdeZone::kBackground;
      sum[static_cast<int>(zone)] += PixelTdeSum(r0, r1, g0, g1, c);
      ++count[static_cast<int>(zone)];
      ++total;
    }
  }
  VBC_CHECK(total > 0);
  TdeZones zones;
  for (int z = 0; z < kNumTdeZones; ++z) {
    zones.tde[z] = static_cast<double>(sum[z]) / (3.0 * static_cast<double>(total));
    zones.share[z] = static_cast<double>(count[z]) / static_cast<double>(total);
  }
  return zones;
}

}  // namespace vbc
