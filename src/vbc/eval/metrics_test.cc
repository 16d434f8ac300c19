#include "vbc/eval/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "vbc/eval/eval_test_util.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

using testing::ActorMask;
using testing::ShiftRight;
using testing::TexturedImage;

const cv::Size kSize(96, 72);

// Adds rounded Gaussian noise of standard deviation sigma (values stay inside [0, 255] for the
// textures used here, so clipping does not bias the error).
cv::Mat AddNoise(const cv::Mat& image, double sigma, uint64_t seed) {
  cv::Mat noise(image.size(), CV_64FC3), out;
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(sigma));
  cv::Mat sum;
  image.convertTo(sum, CV_64FC3);
  sum += noise;
  sum.convertTo(out, CV_8UC3);  // Rounds and saturates.
  return out;
}

TEST(MetricsTest, IdenticalImagesGiveCappedPsnrSsimOneAndNoTemporalError) {
  MetricsOptions options;
  const cv::Mat a = TexturedImage(1, kSize), b = TexturedImage(2, kSize);
  const cv::Mat region = ActorRegion(options, ActorMask(kSize), ActorMask(kSize));
  const PsnrValue psnr = ComputePsnr(options, a, a, region);
  EXPECT_TRUE(psnr.capped);
  EXPECT_EQ(psnr.db, options.psnr_cap_db);
  EXPECT_EQ(psnr.mse, 0);
  for (SsimChannels channels : {SsimChannels::kLuma, SsimChannels::kRgbMean}) {
    options.ssim_channels = channels;
    EXPECT_NEAR(ComputeSsim(options, a, a, region), 1.0, 1e-9) << ToString(channels);
  }
  EXPECT_EQ(ComputeTof(options, a, b, a, b, region), 0.0);
  EXPECT_EQ(ComputeTde(a, b, a, b, region), 0.0);
}

TEST(MetricsTest, NoiseOfKnownSigmaGivesExpectedPsnr) {
  const MetricsOptions options;
  const cv::Mat truth = TexturedImage(3, cv::Size(256, 192), 40, 215);
  const cv::Mat region = ActorRegion(options, ActorMask(truth.size()), ActorMask(truth.size()));
  for (double sigma : {2.0, 5.0, 10.0}) {
    const PsnrValue psnr = ComputePsnr(options, AddNoise(truth, sigma, 7), truth, region);
    EXPECT_FALSE(psnr.capped);
    EXPECT_NEAR(psnr.db, 20 * std::log10(255.0 / sigma), 0.3) << "sigma " << sigma;
  }
}

TEST(MetricsTest, PsnrAgreesWithReference) {
  const MetricsOptions options;
  const cv::Mat truth = TexturedImage(4, kSize);
  const cv::Mat result = AddNoise(ShiftRight(truth, 1), 3, 11);
  const cv::Mat region = ActorRegion(options, ActorMask(kSize), ShiftRight(ActorMask(kSize), 2));
  const PsnrValue fast = ComputePsnr(options, result, truth, region);
  const PsnrValue reference = ComputePsnrReference(options, result, truth, region);
  EXPECT_NEAR(fast.mse, reference.mse, 1e-9 * reference.mse);
  EXPECT_NEAR(fast.db, reference.db, 1e-9);
}

TEST(MetricsTest, SsimAgreesWithReference) {
  MetricsOptions options;
  const cv::Mat truth = TexturedImage(5, kSize);
  const cv::Mat region = ActorRegion(options, ActorMask(kSize), ShiftRight(ActorMask(kSize), 3));
  for (const cv::Mat& result : {AddNoise(truth, 6, 12), ShiftRight(truth, 1), TexturedImage(6, kSize)}) {
    for (SsimChannels channels : {SsimChannels::kLuma, SsimChannels::kRgbMean}) {
      options.ssim_channels = channels;
      const double fast = ComputeSsim(options, result, truth, region);
      const double reference = ComputeSsimReference(options, result, truth, region);
      EXPECT_NEAR(fast, reference, 1e-6) << ToString(channels);
      EXPECT_LT(fast, 0.999);
    }
  }
  // A region touching the image border exercises the reflected borders.
  const cv::Mat full(kSize, CV_8UC1, cv::Scalar(255));
  const cv::Mat noisy = AddNoise(truth, 6, 13);
  EXPECT_NEAR(ComputeSsim(options, noisy, truth, full),
              ComputeSsimReference(options, noisy, truth, full), 1e-6);
}

TEST(MetricsTest, OnePixelShiftLowersPsnrAndSsim) {
  const MetricsOptions options;
  const cv::Mat truth = TexturedImage(7, kSize);
  const cv::Mat shifted = ShiftRight(truth, 1);
  const cv::Mat region =
      ActorRegion(options, ShiftRight(ActorMask(kSize), 1, cv::BORDER_CONSTANT), ActorMask(kSize));
  const PsnrValue psnr = ComputePsnr(options, shifted, truth, region);
  EXPECT_FALSE(psnr.capped);
  EXPECT_TRUE(std::isfinite(psnr.db));
  EXPECT_LT(psnr.db, 30);
  EXPECT_GT(psnr.db, 5);
  const double ssim = ComputeSsim(options, shifted, truth, region);
  EXPECT_LT(ssim, 0.95);
  EXPECT_GT(ssim, 0.0);
}

TEST(MetricsTest, TemporalMetricsSeeAlternatingShiftButNotConstantShiftOfStaticScene) {
  const MetricsOptions options;
  const cv::Mat truth = TexturedImage(8, kSize);
  const cv::Mat region(kSize, CV_8UC1, cv::Scalar(255));
  // Constant shift of a static scene: R_{t+1} − R_t = 0 = G_{t+1} − G_t, both flows ≈ 0.
  const cv::Mat shifted = ShiftRight(truth, 1);
  EXPECT_EQ(ComputeTde(shifted, shifted, truth, truth, region), 0.0);
  EXPECT_LT(ComputeTof(options, shifted, shifted, truth, truth, region), 0.05);
  // Alternating shift (0, 1, 0, ...): the result moves by 1 px per frame, the truth does not.
  EXPECT_GT(ComputeTde(truth, shifted, truth, truth, region), 5.0);
  const double tof = ComputeTof(options, truth, shifted, truth, truth, region);
  EXPECT_GT(tof, 0.5);
  EXPECT_LT(tof, 1.5);
}

TEST(MetricsTest, TdeIsMeanAbsoluteDifferenceOfTemporalDifferences) {
  cv::Mat region(cv::Size(4, 2), CV_8UC1, cv::Scalar(0));
  region.at<uint8_t>(0, 1) = 255;
  cv::Mat r0(region.size(), CV_8UC3, cv::Scalar(10, 10, 10)), r1 = r0.clone();
  cv::Mat g0 = r0.clone(), g1 = r0.clone();
  r1.at<cv::Vec3b>(0, 1) = cv::Vec3b(16, 10, 10);  // R changes by (6, 0, 0).
  g1.at<cv::Vec3b>(0, 1) = cv::Vec3b(10, 7, 10);   // G changes by (0, -3, 0).
  r1.at<cv::Vec3b>(1, 1) = cv::Vec3b(200, 0, 0);   // Outside the region: ignored.
  EXPECT_DOUBLE_EQ(ComputeTde(r0, r1, g0, g1, region), (6.0 + 3.0 + 0.0) / 3.0);
}

// A 20x10 actor rectangle that moves 4 px right between the frames: every zone has a known set of
// pixels, and an error planted in one zone shows in that zone's part of tDE only.
TEST(MetricsTest, TdeZonesPartitionTheRegionAndLocateTheFlicker) {
  MetricsOptions options;
  options.zone_rim_px = 2;
  const cv::Size size(60, 40);
  cv::Mat m0(size, CV_8UC1, cv::Scalar(0)), m1 = m0.clone();
  m0(cv::Rect(10, 10, 20, 10)).setTo(255);
  m1(cv::Rect(14, 10, 20, 10)).setTo(255);
  const cv::Mat region = ActorRegion(options, m0 | m1, m0 | m1);
  const double n = RegionPixelCount(region);
  const cv::Mat g0(size, CV_8UC3, cv::Scalar(50, 60, 70)), g1 = g0.clone();
  // The result equals the truth but where an error of 30 levels (one channel) appears at t+1.
  auto zones_with_error_at = [&](const cv::Rect& where) {
    cv::Mat r1 = g1.clone();
    r1(where).setTo(cv::Scalar(80, 60, 70));
    const TdeZones z = ComputeTdeZones(options, g0, r1, g0, g1, m0, m1, region);
    EXPECT_NEAR(z.tde[0] + z.tde[1] + z.tde[2] + z.tde[3], ComputeTde(g0, r1, g0, g1, region), 1e-12);
    return z;
  };
  // The actor in both frames: x 14..29, y 10..19; farther than 2 px from both edges: x 16..27,
  // y 12..17 (the disc of radius 2 reaches 2 px along the axes).
  const TdeZones none = zones_with_error_at(cv::Rect(0, 0, 0, 0));
  EXPECT_NEAR(none.share[0], 12 * 6 / n, 1e-12);
  EXPECT_NEAR(none.share[1], (16 * 10 - 12 * 6) / n, 1e-12);
  EXPECT_NEAR(none.share[2], 2 * 4 * 10 / n, 1e-12);  // x 10..13 and 30..33
  EXPECT_NEAR(none.share[0] + none.share[1] + none.share[2] + none.share[3], 1.0, 1e-12);
  for (double t : none.tde) EXPECT_EQ(t, 0.0);
  const struct {
    cv::Rect where;
    TdeZone zone;
  } cases[] = {{cv::Rect(20, 14, 2, 2), TdeZone::kInterior},
               {cv::Rect(14, 10, 2, 2), TdeZone::kRim},
               {cv::Rect(31, 12, 2, 2), TdeZone::kSwept},
               {cv::Rect(35, 14, 2, 2), TdeZone::kBackground}};  // the dilation band, x 34..36
  for (const auto& c : cases) {
    const TdeZones z = zones_with_error_at(c.where);
    for (int k = 0; k < kNumTdeZones; ++k) {
      EXPECT_NEAR(z.tde[k], k == static_cast<int>(c.zone) ? 4 * 30 / (3 * n) : 0.0, 1e-12)
          << ToString(c.zone) << " planted, zone " << ToString(static_cast<TdeZone>(k));
    }
  }
  // Outside the region nothing counts.
  for (double t : zones_with_error_at(cv::Rect(45, 14, 2, 2)).tde) EXPECT_EQ(t, 0.0);
}

TEST(MetricsTest, RegionIsDilatedUnionOfMasks) {
  MetricsOptions options;
  options.region_dilation_px = 3;
  const cv::Size size(40, 30);
  cv::Mat a(size, CV_8UC1, cv::Scalar(0)), b = a.clone();
  a.at<uint8_t>(10, 10) = 255;
  b.at<uint8_t>(20, 30) = 255;
  const cv::Mat region = ActorRegion(options, a, b);
  for (cv::Point centre : {cv::Point(10, 10), cv::Point(30, 20)}) {
    EXPECT_TRUE(region.at<uint8_t>(centre));
    EXPECT_TRUE(region.at<uint8_t>(centre + cv::Point(3, 0)));
    EXPECT_TRUE(region.at<uint8_t>(centre + cv::Point(0, -3)));
    EXPECT_TRUE(region.at<uint8_t>(centre + cv::Point(2, 2)));   // Distance 2.8.
    EXPECT_FALSE(region.at<uint8_t>(centre + cv::Point(4, 0)));  // Distance 4.
    EXPECT_FALSE(region.at<uint8_t>(centre + cv::Point(3, 3)));  // Distance 4.2.
  }
  // Two disjoint disks of the same area.
  const cv::Mat only_a = ActorRegion(options, a, cv::Mat::zeros(size, CV_8UC1));
  EXPECT_EQ(RegionPixelCount(region), 2 * RegionPixelCount(only_a));
  options.region_dilation_px = 0;
  EXPECT_EQ(RegionPixelCount(ActorRegion(options, a, b)), 2);
}

TEST(MetricsTest, OptionsCheckNamesFieldAndValue) {
  MetricsOptions options;
  EXPECT_NO_THROW(options.Check());
  options.ssim_window = 10;
  try {
    options.Check();
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ssim_window = 10"), std::string::npos) << e.what();
  }
  options = {};
  options.region_dilation_px = -1;
  EXPECT_THROW(options.Check(), InputError);
  options = {};
  options.psnr_cap_db = 0;
  EXPECT_THROW(options.Check(), InputError);
  options = {};
  options.ssim_sigma = -1;
  EXPECT_THROW(options.Check(), InputError);
  options = {};
  options.zone_rim_px = 0;
  try {
    options.Check();
    ADD_FAILURE() << "zone_rim_px 0 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("zone_rim_px"), std::string::npos) << e.what();
  }
}

TEST(MetricsTest, EnumNamesRoundTripAndUnknownNamesListAccepted) {
  for (SsimChannels c : {SsimChannels::kLuma, SsimChannels::kRgbMean}) {
    EXPECT_EQ(SsimChannelsFromString(ToString(c)), c);
  }
  for (FlowPreset p : {FlowPreset::kUltrafast, FlowPreset::kFast, FlowPreset::kMedium}) {
    EXPECT_EQ(FlowPresetFromString(ToString(p)), p);
  }
  try {
    FlowPresetFromString("slow");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ultrafast, fast, medium"), std::string::npos);
  }
  EXPECT_THROW(SsimChannelsFromString("rgb"), InputError);
}

}  // namespace
}  // namespace vbc
