#include "vbc/synthesis/temporal_filter.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>

#include "vbc/raster/rasterizer.h"
#include "vbc/synthesis/lighting.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

constexpr int kWidth = 96, kHeight = 72;

Camera TestCamera() {
  Camera c;
  c.width = kWidth;
  c.height = kHeight;
  c.fx = c.fy = 100;
  c.cx = (kWidth - 1) / 2.0;
  c.cy = (kHeight - 1) / 2.0;
  return c;
}

// A square card 0.6 m wide at depth `z`, centred at (x, 0); two triangles.
std::vector<Vec3f> Card(float x, float z) {
  return {Vec3f(x - 0.3f, -0.3f, z), Vec3f(x + 0.3f, -0.3f, z), Vec3f(x + 0.3f, 0.3f, z), Vec3f(x - 0.3f, 0.3f, z)};
}
const std::vector<Vec3i> kFaces = {Vec3i(0, 1, 2), Vec3i(0, 2, 3)};

TargetSurface Surface(const std::vector<Vec3f>& positions, const std::vector<Vec3i>& faces = kFaces) {
  RasterOptions o;
  o.compute_barycentrics = true;
  o.compute_labels = false;
  RasterBuffers b;
  Rasterize(o, TestCamera(), positions, faces, {}, &b);
  return MakeTargetSurface(TestCamera(), positions, &b);
}

// The card's texture: a colour that depends on the surface point (card-local u), the same in
// every frame wherever the card is.
cv::Vec3b Texture(double u) {
  return cv::Vec3b(static_cast<uint8_t>(60 + 120 * (0.5 + 0.5 * std::sin(9 * u))), 90,
                   static_cast<uint8_t>(200 - 100 * u));
}

// Frame of the card at `x` (world): the texture where the card is, grey elsewhere, plus noise.
struct Frame {
  TargetSurface surface;
  cv::Mat bgr, alpha;
};
Frame Render(float x, double noise_sigma, unsigned seed) {
  Frame f;
  f.surface = Surface(Card(x, 2.0f));
  f.bgr = cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(120, 120, 120));
  f.alpha = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, noise_sigma);
  const Camera cam = TestCamera();
  for (int y = 0; y < kHeight; ++y) {
    for (int px = 0; px < kWidth; ++px) {
      if (f.surface.face_id[y * kWidth + px] < 0) continue;
      const Vec3d p = cam.Unproject(Vec2d(px, y), 2.0);
      const double u = (p.x() - x + 0.3) / 0.6;
      cv::Vec3b c = Texture(u);
      for (int k = 0; k < 3; ++k) c[k] = cv::saturate_cast<uint8_t>(c[k] + (noise_sigma > 0 ? noise(rng) : 0));
      f.bgr.at<cv::Vec3b>(y, px) = c;
      f.alpha.at<uint8_t>(y, px) = 255;
    }
  }
  return f;
}

FilterInput Input(int t, const Frame& f) { return FilterInput{t, &f.bgr, &f.alpha, &f.surface}; }

// Mean absolute difference to the noise-free frame over the centre frame's card.
double ErrorToClean(const cv::Mat& image, const Frame& clean) {
  double sum = 0;
  int n = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      if (!clean.alpha.at<uint8_t>(y, x)) continue;
      for (int k = 0; k < 3; ++k) sum += std::abs(image.at<cv::Vec3b>(y, x)[k] - clean.bgr.at<cv::Vec3b>(y, x)[k]);
      n += 3;
    }
  }
  return sum / n;
}

// Covers the card's outermost pixels of `f` half (alpha 128, the composite half texture, half
// `backdrop`); returns those pixels.
cv::Mat CoverRimHalf(const cv::Mat& backdrop, Frame* f) {
  cv::Mat covered = f->alpha > 0, inner;
  cv::erode(covered, inner, cv::Mat());
  const cv::Mat rim = covered & ~inner;
  cv::Mat half;
  cv::addWeighted(f->bgr, 0.5, backdrop, 0.5, 0, half);
  half.copyTo(f->bgr, rim);
  f->alpha.setTo(128, rim);
  return rim;
}

TEST(TemporalFilterTest, IdenticalStillFramesAreLeftAsTheyAre) {
  const Frame a = Render(0, 0, 1), b = Render(0, 0, 1), c = Render(0, 0, 1);
  int filtered = 0;
  const cv::Mat out = FilterAlongSurface(TemporalFilterOptions{}, kFaces, Input(5, b), {Input(4, a), Input(6, c)}, &filtered);
  EXPECT_EQ(cv::norm(out, b.bgr, cv::NORM_INF), 0);
  EXPECT_EQ(filtered, cv::countNonZero(b.alpha));
}

TEST(TemporalFilterTest, FollowsTheSurfaceOfAMovingCard) {
  // The card moves 0.05 m (2.5 px) per frame; its texture moves with it. Each neighbour's sample
  // of a surface point is that point's colour (up to bilinear interpolation), so filtering keeps
  // the texture where it is instead of smearing it.
  std::vector<Frame> frames;
  for (int t = 0; t < 7; ++t) frames.push_back(Render(-0.15f + 0.05f * t, 0, 1));
  std::vector<FilterInput> window;
  for (int t = 0; t < 7; ++t) window.push_back(Input(t, frames[t]));
  TemporalFilterOptions options;
  options.sigma_color = 1e6;  // no gate: any misplacement would show
  const cv::Mat out = FilterAlongSurface(options, kFaces, window[3], window);
  EXPECT_LT(ErrorToClean(out, frames[3]), 1.5);
  // Averaging the same pixels without following the card smears the texture.
  cv::Mat naive;
  cv::Mat sum = cv::Mat::zeros(kHeight, kWidth, CV_32FC3);
  for (const Frame& f : frames) cv::accumulate(f.bgr, sum);
  sum.convertTo(naive, CV_8UC3, 1.0 / frames.size());
  EXPECT_GT(ErrorToClean(naive, frames[3]), 5 * ErrorToClean(out, frames[3]));
}

TEST(TemporalFilterTest, AveragesNoiseAway) {
  std::vector<Frame> noisy, clean;
  for (int t = 0; t < 7; ++t) {
    noisy.push_back(Render(-0.15f + 0.05f * t, 6.0, 100 + t));
    clean.push_back(Render(-0.15f + 0.05f * t, 0, 1));
  }
  std::vector<FilterInput> window;
  for (int t = 0; t < 7; ++t) window.push_back(Input(t, noisy[t]));
  const double before = ErrorToClean(noisy[3].bgr, clean[3]);
  const cv::Mat out = FilterAlongSurface(TemporalFilterOptions{}, kFaces, window[3], window);
  const double after = ErrorToClean(out, clean[3]);
  EXPECT_GT(before, 4.0);
  // 7 frames with nearly equal weights (sigma 15 frames): the noise falls to about 1/sqrt(7) = 0.38
  // of itself; bilinear sampling of the neighbours averages a little more.
  EXPECT_LT(after, 0.5 * before);
  // Frames beyond the radius are ignored.
  TemporalFilterOptions off;
  off.radius = 0;
  EXPECT_EQ(cv::norm(FilterAlongSurface(off, kFaces, window[3], window), noisy[3].bgr, cv::NORM_INF), 0);
}

TEST(TemporalFilterTest, HiddenPointsAndOtherColoursAreNotMixedIn) {
  const Frame centre = Render(0, 0, 1);
  // In the neighbour a second card in front hides the first one: its colour must not come in.
  Frame hidden = Render(0, 0, 1);
  std::vector<Vec3f> both = Card(0, 2.0f);
  for (const Vec3f& p : Card(0, 1.0f)) both.push_back(p);
  const std::vector<Vec3i> faces = {Vec3i(0, 1, 2), Vec3i(0, 2, 3), Vec3i(4, 5, 6), Vec3i(4, 6, 7)};
  hidden.surface.depth = Surface(both, faces).depth;  // the z-buffer sees the front card
  hidden.bgr.setTo(cv::Scalar(0, 255, 0), hidden.alpha);
  const cv::Mat out = FilterAlongSurface(TemporalFilterOptions{}, kFaces, Input(0, centre), {Input(1, hidden)});
  EXPECT_EQ(cv::norm(out, centre.bgr, cv::NORM_INF), 0);

  // A neighbour of a very different colour (a source switch) is gated out.
  Frame green = Render(0, 0, 1);
  green.bgr.setTo(cv::Scalar(0, 255, 0), green.alpha);
  TemporalFilterOptions gate;
  gate.sigma_color = 10;
  const cv::Mat gated = FilterAlongSurface(gate, kFaces, Input(0, centre), {Input(1, green)});
  EXPECT_LE(cv::norm(gated, centre.bgr, cv::NORM_INF), 1);
}

TEST(TemporalFilterTest, SpillOutsideTheSilhouetteFollowsTheNearestSurfacePoint) {
  // The moving card of frame 3 has a one-pixel ring of red spill just outside its silhouette (as
  // the alpha band of warped masks gives); the other frames have none there.
  std::vector<Frame> frames;
  for (int t = 0; t < 7; ++t) frames.push_back(Render(-0.15f + 0.05f * t, 0, 1));
  Frame& centre = frames[3];
  cv::Mat covered = centre.alpha > 0, ring;
  cv::dilate(covered, ring, cv::Mat());
  ring &= ~covered;
  ASSERT_GT(cv::countNonZero(ring), 40);
  centre.bgr.setTo(cv::Scalar(0, 0, 255), ring);
  centre.alpha.setTo(128, ring);
  std::vector<FilterInput> window;
  for (int t = 0; t < 7; ++t) window.push_back(Input(t, frames[t]));
  TemporalFilterOptions options;
  options.sigma_color = 1e6;
  const cv::Mat out = FilterAlongSurface(options, kFaces, window[3], window);
  // The neighbours show the grey background there: the spill is averaged toward it.
  const cv::Vec3d grey(120, 120, 120), red(0, 0, 255);
  double before = 0, after = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      if (!ring.at<uint8_t>(y, x)) continue;
      const cv::Vec3b o = out.at<cv::Vec3b>(y, x);
      after += cv::norm(cv::Vec3d(o[0], o[1], o[2]) - grey);
      before += cv::norm(red - grey);
    }
  }
  EXPECT_LT(after, 0.3 * before);
  // Pixels of no actor stay as they are.
  const cv::Mat elsewhere = centre.alpha == 0;
  cv::Mat diff;
  cv::absdiff(out, centre.bgr, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero(diff & elsewhere), 0);
}

TEST(TemporalFilterTest, PartlyCoveredRimPixelsKeepTheirCoverage) {
  // The card's outermost pixels in frame 1 are covered half (alpha 128): their composite is half
  // texture, half grey backdrop. The neighbours see those surface points fully covered.
  std::vector<Frame> frames = {Render(0, 0, 1), Render(0, 0, 1), Render(0, 0, 1)};
  Frame& centre = frames[1];
  const cv::Mat backdrop(kHeight, kWidth, CV_8UC3, cv::Scalar(120, 120, 120));
  const cv::Mat rim = CoverRimHalf(backdrop, &centre);
  ASSERT_GT(cv::countNonZero(rim), 40);
  std::vector<FilterInput> window;
  for (int t = 0; t < 3; ++t) window.push_back(Input(t, frames[t]));
  window[1].backdrop = &backdrop;
  TemporalFilterOptions options;
  options.sigma_color = 1e6;
  auto rim_error = [&](const cv::Mat& out) {  // largest change of a rim pixel
    cv::Mat diff;
    cv::absdiff(out, centre.bgr, diff);
    double worst = 0;
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        if (!rim.at<uint8_t>(y, x)) continue;
        for (int k = 0; k < 3; ++k) worst = std::max(worst, static_cast<double>(diff.at<cv::Vec3b>(y, x)[k]));
      }
    }
    return worst;
  };
  // The actor colour of a rim pixel is what the neighbours show: filtering changes nothing but
  // rounding.
  EXPECT_LE(rim_error(FilterAlongSurface(options, kFaces, window[1], window)), 2);
  // Averaged as composites (no backdrop), the rim is pulled toward the opaque texture.
  window[1].backdrop = nullptr;
  EXPECT_GT(rim_error(FilterAlongSurface(options, kFaces, window[1], window)), 15);
}

TEST(TemporalFilterTest, PartlyCoveredTapsGiveTheirActorColour) {
  // Frame 1 is opaque and 20 levels too bright; its neighbour, frame 2, is exact but its card's
  // outermost pixels are covered half over a grey backdrop.
  std::vector<Frame> frames = {Render(0, 0, 1), Render(0, 0, 1)};
  Frame& centre = frames[0];
  Frame& neighbour = frames[1];
  cv::add(centre.bgr, cv::Scalar::all(20), centre.bgr, centre.alpha);
  const cv::Mat clean = Render(0, 0, 1).bgr;
  const cv::Mat backdrop(kHeight, kWidth, CV_8UC3, cv::Scalar(120, 120, 120));
  const cv::Mat rim = CoverRimHalf(backdrop, &neighbour);
  ASSERT_GT(cv::countNonZero(rim), 40);
  cv::Mat inner = (neighbour.alpha == 255);
  TemporalFilterOptions options;
  options.sigma_color = 1e6;
  FilterInput c{1, &centre.bgr, &centre.alpha, &centre.surface, &backdrop};
  FilterInput n{2, &neighbour.bgr, &neighbour.alpha, &neighbour.surface, &backdrop};
  const double w = options.TapWeight(1, 2);
  // Mean error of the centre's rim pixels against the clean texture, and its value if the
  // neighbour's tap is its actor colour: the 20 levels shrink to 20 / (1 + w).
  auto rim_error = [&](const cv::Mat& out) {
    cv::Mat diff;
    cv::absdiff(out, clean, diff);
    return cv::mean(diff, rim)[1];
  };
  const double unmixed = 20 / (1 + w);
  EXPECT_NEAR(rim_error(FilterAlongSurface(options, kFaces, c, {c, n})), unmixed, 1.5);
  // Without the neighbour's backdrop its partly covered samples are no taps: the rim stays.
  n.backdrop = nullptr;
  EXPECT_NEAR(rim_error(FilterAlongSurface(options, kFaces, c, {c, n})), 20, 0.5);
  // The inside, covered fully in both, is averaged either way.
  cv::Mat diff;
  cv::absdiff(FilterAlongSurface(options, kFaces, c, {c, n}), clean, diff);
  EXPECT_NEAR(cv::mean(diff, inner)[1], unmixed, 1.0);
}

TEST(TemporalFilterTest, FarTapsAreTheEvenFramesWeighingForTwo) {
  TemporalFilterOptions o;
  o.radius = 15;
  o.sigma_frames = 15;
  o.dense_radius = 4;
  EXPECT_EQ(o.TapWeight(20, 20), 1);
  EXPECT_DOUBLE_EQ(o.TapWeight(20, 17), std::exp(-0.5 * 9 / (15.0 * 15.0)));
  EXPECT_DOUBLE_EQ(o.TapWeight(20, 26), 2 * std::exp(-0.5 * 36 / (15.0 * 15.0)));
  EXPECT_EQ(o.TapWeight(20, 27), 0);
  EXPECT_EQ(o.TapWeight(20, 36), 0);  // beyond the radius
  // Frames t and t + 1 share their far taps, so the average does not alternate.
  for (int s = 30; s <= 35; ++s) EXPECT_EQ(o.TapWeight(20, s) > 0, o.TapWeight(21, s) > 0) << s;
  // The window's weight is about that of the dense window it stands for.
  double sparse = 0, dense = 0;
  for (int s = 5; s <= 35; ++s) {
    sparse += o.TapWeight(20, s);
    dense += std::exp(-0.5 * (s - 20) * (s - 20) / (15.0 * 15.0));
  }
  EXPECT_NEAR(sparse / dense, 1.0, 0.06);
}

TEST(TemporalFilterTest, WindowsCutByTheVideosEndsAreShifted) {
  TemporalFilterOptions o;
  o.radius = 15;
  o.num_frames = 90;
  auto reach = [&](int t, bool last) {
    int r = last ? -1 : 90;
    for (int s = 0; s < 90; ++s) {
      if (o.TapWeight(t, s) > 0) r = last ? std::max(r, s) : std::min(r, s);
    }
    return r;
  };
  // Frame 0's window is frames 0-30, frame 89's 59-89: as wide as a frame's in the middle.
  EXPECT_GE(reach(0, true), 29);
  EXPECT_LE(reach(89, false), 60);
  EXPECT_EQ(o.TapWeight(0, 32), 0);
  EXPECT_EQ(o.TapWeight(89, 58), 0);
  // Windows inside the video are as before; without the frame count (or with the shift off) a
  // cut window is only cut.
  for (int s = 0; s < 90; ++s) {
    TemporalFilterOptions plain;
    plain.radius = 15;
    EXPECT_EQ(o.TapWeight(45, s), plain.TapWeight(45, s)) << s;
    if (plain.TapWeight(0, s) > 0) EXPECT_LE(s, 15);
  }
  o.shift_at_ends = false;
  EXPECT_EQ(o.TapWeight(0, 30), 0);
  o.num_frames = -1;
  EXPECT_THROW(o.Check(), InputError);
}

TEST(TemporalFilterTest, BadOptionsAreInputErrors) {
  TemporalFilterOptions o;
  o.radius = -1;
  EXPECT_THROW(o.Check(), InputError);
  o = {};
  o.sigma_color = 0;
  EXPECT_THROW(o.Check(), InputError);
  o = {};
  o.sigma_frames = std::nan("");
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace vbc

namespace vbc {
namespace {

TEST(TemporalFilterTest, RelitTapsFollowTheCentresShading) {
  // A still card whose neighbours' surfaces face another way (their world normals turned 90
  // degrees), lit by a model in which that makes them darker: irradiance 1 - 0.5 z, so 1.5 facing
  // the camera (normal -z) and 1 facing +x. Their colours are the centre's in that light.
  const LightingModel lighting({Vec3f(1, 1, 1), Vec3f::Zero(), Vec3f::Zero(), Vec3f(-0.5f, -0.5f, -0.5f), Vec3f::Zero(),
                                Vec3f::Zero(), Vec3f::Zero(), Vec3f::Zero(), Vec3f::Zero()});
  ASSERT_TRUE(lighting.valid());
  Frame centre = Render(0, 0, 1), before = Render(0, 0, 1), after = Render(0, 0, 1);
  centre.surface.irradiance.assign(4, lighting.Irradiance(Vec3f(0, 0, -1)));
  for (Frame* f : {&before, &after}) {
    f->surface.irradiance.assign(4, lighting.Irradiance(Vec3f(1, 0, 0)));
    const Vec3f darker = lighting.Gain(Vec3f(1, 0, 0), 1, Vec3f(0, 0, -1), 1);
    EXPECT_NEAR(darker.x(), 1 / 1.5f, 1e-5);
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        if (f->alpha.at<uint8_t>(y, x)) f->bgr.at<cv::Vec3b>(y, x) = ApplyGain(f->bgr.at<cv::Vec3b>(y, x), darker);
      }
    }
  }
  const std::vector<FilterInput> window = {Input(4, before), Input(6, after)};
  const cv::Mat relit = FilterAlongSurface(TemporalFilterOptions{}, kFaces, Input(5, centre), window);
  Frame unlit = Render(0, 0, 1);  // the centre without irradiances
  const cv::Mat plain = FilterAlongSurface(TemporalFilterOptions{}, kFaces, Input(5, unlit), window);
  // Relit, the taps agree with the centre (up to 8-bit rounding); with a centre that carries no
  // irradiance (not relit), they darken it.
  EXPECT_LT(ErrorToClean(relit, centre), 1.0);
  EXPECT_GT(ErrorToClean(plain, unlit), 10.0);
}

}  // namespace
}  // namespace vbc
