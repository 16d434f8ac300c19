// Colour transfer and Poisson blending: known transforms recovered, known Poisson solutions
// (identity, constant offsets and linear ramps removed, harmonic interpolation), the discrete
// equation satisfied, and bad inputs rejected; hole filling from the nearest pixel of the same
// label.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "vbc/synthesis/color_transfer.h"
#include "vbc/synthesis/nearest_pixel.h"
#include "vbc/synthesis/poisson.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

cv::Mat RandomImage(int width, int height, int lo, int hi, uint64_t seed) {
  cv::Mat image(height, width, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(lo), cv::Scalar::all(hi + 1));
  return image;
}

double MaxAbsDiff(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask = cv::Mat()) {
  cv::Mat af, bf;
  a.convertTo(af, CV_64FC3);
  b.convertTo(bf, CV_64FC3);
  return cv::norm(af, bf, cv::NORM_INF, mask);
}

// ---------------------------------------------------------------------------------------------
// Colour transfer

// t = A s + b for 8-bit colours, rounded and clamped.
cv::Mat ApplyExact(const Mat3d& A, const Vec3d& b, const cv::Mat& source) {
  cv::Mat out = source.clone();
  ColorTransform{A, b}.ApplyInPlace(cv::Mat(), &out);
  return out;
}

TEST(ColorTransfer, RecoversAnExactIntegerTransform) {
  // Integer A keeps A s + b integral: noise-free 8-bit data, with cross terms and a negative entry.
  const cv::Mat source = RandomImage(80, 60, 0, 100, 1);
  Mat3d A;
  A << 2, 0, 0, 1, 1, 0, 0, -1, 1;
  const Vec3d b(10, 20, 120);
  const cv::Mat target = ApplyExact(A, b, source);
  const cv::Mat mask(source.size(), CV_8U, cv::Scalar(255));
  for (ColorFitLoss loss : {ColorFitLoss::kLeastSquares, ColorFitLoss::kHuber, ColorFitLoss::kTukey}) {
    ColorFitOptions options;
    options.ridge_lambda = 0;
    options.loss = loss;
    const ColorFitSummary fit = FitColorTransform(options, source, target, mask);
    SCOPED_TRACE(ToString(loss));
    EXPECT_TRUE(fit.fitted);
    EXPECT_EQ(fit.num_pixels, 80 * 60);
    EXPECT_LT((fit.transform.A - A).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((fit.transform.b - b).cwiseAbs().maxCoeff(), 1e-6 * 255);
    EXPECT_LT(fit.rms_after, 1e-6);
    EXPECT_GT(fit.rms_before, 10);
  }
}

TEST(ColorTransfer, RecoversAFractionalTransformUpToQuantization) {
  const cv::Mat source = RandomImage(100, 100, 20, 200, 2);
  Mat3d A;
  A << 0.9, 0.05, -0.02, 0.1, 1.1, 0.03, -0.05, 0.02, 0.95;
  const Vec3d b(8, -12, 5);
  const cv::Mat target = ApplyExact(A, b, source);  // rounding: noise of 0.29 levels RMS
  const cv::Mat mask(source.size(), CV_8U, cv::Scalar(1));
  const ColorFitSummary fit = FitColorTransform(ColorFitOptions{}, source, target, mask);
  EXPECT_TRUE(fit.fitted);
  EXPECT_LT((fit.transform.A - A).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_LT((fit.transform.b - b).cwiseAbs().maxCoeff(), 0.5);
  EXPECT_LT(fit.rms_after, 0.6);  // quantization of three channels: sqrt(3/12) = 0.5
  EXPECT_LT(fit.rms_after, fit.rms_before);
}

TEST(ColorTransfer, RobustFitIgnoresTwentyPercentOutliers) {
  const cv::Mat source = RandomImage(100, 100, 20, 200, 3);
  Mat3d A;
  A << 0.9, 0.05, -0.02, 0.1, 1.1, 0.03, -0.05, 0.02, 0.95;
  const Vec3d b(8, -12, 5);
  cv::Mat target = ApplyExact(A, b, source);
  // 20% misaligned pixels: their targets are unrelated colours.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> level(0, 255);
  std::bernoulli_distribution outlier(0.2);
  int outliers = 0;
  for (int y = 0; y < target.rows; ++y) {
    for (int x = 0; x < target.cols; ++x) {
      if (!outlier(rng)) continue;
      target.at<cv::Vec3b>(y, x) = cv::Vec3b(level(rng), level(rng), level(rng));
      ++outliers;
    }
  }
  const cv::Mat mask(source.size(), CV_8U, cv::Scalar(1));
  ColorFitOptions plain;
  plain.loss = ColorFitLoss::kLeastSquares;
  const double plain_error =
      (FitColorTransform(plain, source, target, mask).transform.A - A).cwiseAbs().maxCoeff();
  EXPECT_GT(plain_error, 0.05) << "the outliers must matter to plain least squares";
  for (ColorFitLoss loss : {ColorFitLoss::kHuber, ColorFitLoss::kTukey}) {
    ColorFitOptions options;
    options.loss = loss;
    const ColorFitSummary fit = FitColorTransform(options, source, target, mask);
    SCOPED_TRACE(ToString(loss));
    EXPECT_LT((fit.transform.A - A).cwiseAbs().maxCoeff(), 0.02);
    EXPECT_LT((fit.transform.b - b).cwiseAbs().maxCoeff(), 0.02 * 255);
    EXPECT_NEAR(fit.inlier_fraction, 1.0 - double(outliers) / target.total(), 0.05);
    EXPECT_GT(fit.iterations, 1);
  }
}

TEST(ColorTransfer, TooFewPixelsGiveTheIdentity) {
  const cv::Mat source = RandomImage(40, 30, 0, 255, 4);
  const cv::Mat target = RandomImage(40, 30, 0, 255, 5);
  cv::Mat mask(source.size(), CV_8U, cv::Scalar(0));
  mask(cv::Rect(0, 0, 5, 2)).setTo(1);  // 10 pixels
  ColorFitOptions options;
  options.min_pixels = 100;
  const ColorFitSummary fit = FitColorTransform(options, source, target, mask);
  EXPECT_FALSE(fit.fitted);
  EXPECT_EQ(fit.num_pixels, 10);
  EXPECT_TRUE(fit.transform.IsIdentity());
  EXPECT_NE(fit.note.find("min_pixels"), std::string::npos) << fit.note;
  EXPECT_DOUBLE_EQ(fit.rms_after, fit.rms_before);
  // No overlap at all.
  EXPECT_FALSE(FitColorTransform(options, source, target, cv::Mat::zeros(source.size(), CV_8U))
                   .fitted);
}

TEST(ColorTransfer, FlatOverlapFitsTheOffsetOnly) {
  const cv::Mat source(20, 20, CV_8UC3, cv::Scalar(100, 110, 120));
  const cv::Mat target(20, 20, CV_8UC3, cv::Scalar(90, 130, 121));
  const cv::Mat mask(source.size(), CV_8U, cv::Scalar(1));
  for (double lambda : {0.0, 1e-4}) {
    ColorFitOptions options;
    options.ridge_lambda = lambda;
    const ColorFitSummary fit = FitColorTransform(options, source, target, mask);
    EXPECT_TRUE(fit.fitted);
    EXPECT_LT((fit.transform.A - Mat3d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((fit.transform.b - Vec3d(-10, 20, 1)).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT(fit.rms_after, 1e-6);
    if (lambda == 0) {
      EXPECT_NE(fit.note.find("offset only"), std::string::npos);
    }
  }
}

TEST(ColorTransfer, StrongRidgeKeepsTheIdentityMatrixAndFitsTheMeanOffset) {
  const cv::Mat source = RandomImage(50, 50, 0, 200, 6);
  Mat3d A;
  A << 1.2, 0.1, 0, 0, 0.8, 0, 0.1, 0, 1;
  const cv::Mat target = ApplyExact(A, Vec3d(5, 5, 5), source);
  const cv::Mat mask(source.size(), CV_8U, cv::Scalar(1));
  ColorFitOptions options;
  options.ridge_lambda = 1e9;
  options.loss = ColorFitLoss::kLeastSquares;
  const ColorFitSummary fit = FitColorTransform(options, source, target, mask);
  cv::Mat s64, t64;
  source.convertTo(s64, CV_64FC3);
  target.convertTo(t64, CV_64FC3);
  const cv::Scalar mean_offset = cv::mean(t64) - cv::mean(s64);
  EXPECT_LT((fit.transform.A - Mat3d::Identity()).cwiseAbs().maxCoeff(), 1e-6);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(fit.transform.b[c], mean_offset[c], 1e-3);
}

TEST(ColorTransfer, ApplyRoundsClampsAndKeepsUnmaskedPixels) {
  ColorTransform transform;
  transform.A = 2 * Mat3d::Identity();
  transform.b = Vec3d(-500, 0.4, 0.6);
  EXPECT_EQ(transform.Apply(cv::Vec3b(200, 100, 10)), cv::Vec3b(0, 200, 21));
  transform.b = Vec3d(0, 0, 0);
  EXPECT_EQ(transform.Apply(cv::Vec3b(200, 100, 10)), cv::Vec3b(255, 200, 20));
  EXPECT_FALSE(transform.IsIdentity());
  EXPECT_TRUE(ColorTransform{}.IsIdentity());

  cv::Mat image(4, 4, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::Mat mask = cv::Mat::zeros(image.size(), CV_8U);
  mask.at<uchar>(1, 2) = 1;
  transform.ApplyInPlace(mask, &image);
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 4; ++x) {
      const cv::Vec3b expected = (y == 1 && x == 2) ? cv::Vec3b(20, 40, 60) : cv::Vec3b(10, 20, 30);
      EXPECT_EQ(image.at<cv::Vec3b>(y, x), expected) << x << "," << y;
    }
  }
}

TEST(ColorTransfer, JsonRoundTrip) {
  ColorTransform transform;
  transform.A << 1, 2, 3, 4, 5, 6, 7, 8, 9.5;
  transform.b = Vec3d(-1, 0.25, 3);
  const ColorTransform back = ColorTransformFromJson(transform.ToJson(), "test");
  EXPECT_EQ(back.A, transform.A);
  EXPECT_EQ(back.b, transform.b);
  EXPECT_THROW(ColorTransformFromJson(Json{{"A", 1}}, "test"), InputError);
  EXPECT_EQ(ColorFitLossFromString("TUKEY"), ColorFitLoss::kTukey);
  EXPECT_THROW(ColorFitLossFromString("l1"), InputError);
  EXPECT_TRUE(ColorFitSummary{}.ToJson().contains("rms_after"));
}

TEST(ColorTransfer, BadInputsThrow) {
  const cv::Mat source = RandomImage(40, 30, 0, 255, 8);
  const cv::Mat mask(source.size(), CV_8U, cv::Scalar(1));
  const ColorFitOptions options;
  EXPECT_THROW(FitColorTransform(options, source, source, cv::Mat(29, 40, CV_8U, cv::Scalar(1))),
               InputError);
  EXPECT_THROW(FitColorTransform(options, source, RandomImage(41, 30, 0, 255, 9), mask),
               InputError);
  EXPECT_THROW(FitColorTransform(options, source, source, cv::Mat(source.size(), CV_32F)),
               InputError);
  cv::Mat gray(source.size(), CV_8U, cv::Scalar(0));
  EXPECT_THROW(FitColorTransform(options, gray, gray, mask), InputError);
  ColorFitOptions bad;
  bad.ridge_lambda = -1;
  EXPECT_THROW(FitColorTransform(bad, source, source, mask), InputError);
  cv::Mat image = source.clone();
  EXPECT_THROW(ColorTransform{}.ApplyInPlace(cv::Mat(3, 3, CV_8U), &image), InputError);
}

// ---------------------------------------------------------------------------------------------
// Poisson blending

// A region of two components: a disc that touches the left image border and an ellipse inside.
cv::Mat TwoBlobs(int width, int height) {
  cv::Mat mask = cv::Mat::zeros(height, width, CV_8U);
  cv::circle(mask, cv::Point(5, height / 2), height / 4, cv::Scalar(255), cv::FILLED);
  cv::ellipse(mask, cv::Point(3 * width / 4, height / 3), cv::Size(width / 8, height / 6), 30, 0,
              360, cv::Scalar(255), cv::FILLED);
  return mask;
}

// Both borders with both solvers.
std::vector<PoissonOptions> AllOptions() {
  std::vector<PoissonOptions> all;
  for (PoissonBorder border : {PoissonBorder::kNeumann, PoissonBorder::kDestination}) {
    for (PoissonSolver solver : {PoissonSolver::kMultigrid, PoissonSolver::kDirect}) {
      PoissonOptions options;
      options.border = border;
      options.solver = solver;
      all.push_back(options);
    }
  }
  return all;
}

cv::Mat ToFloat(const cv::Mat& image) {
  cv::Mat f;
  image.convertTo(f, CV_32FC3);
  return f;
}

// Max over p in Ω of |sum_{q in N(p)} (f_p - f_q) - sum_{q in N(p)} (g_p - g_q)|, N(p) the
// in-image 4-neighbours (all neighbours of an Ω pixel are in-image for kDestination).
double MaxEquationResidual(const cv::Mat& f, const cv::Mat& g, const cv::Mat& region) {
  double worst = 0;
  const int dx[4] = {-1, 1, 0, 0}, dy[4] = {0, 0, -1, 1};
  for (int y = 0; y < f.rows; ++y) {
    for (int x = 0; x < f.cols; ++x) {
      if (region.at<uchar>(y, x) == 0) continue;
      for (int c = 0; c < 3; ++c) {
        double lf = 0, lg = 0;
        for (int k = 0; k < 4; ++k) {
          const int qx = x + dx[k], qy = y + dy[k];
          if (qx < 0 || qy < 0 || qx >= f.cols || qy >= f.rows) continue;
          lf += double(f.at<cv::Vec3f>(y, x)[c]) - f.at<cv::Vec3f>(qy, qx)[c];
          lg += double(g.at<cv::Vec3f>(y, x)[c]) - g.at<cv::Vec3f>(qy, qx)[c];
        }
        worst = std::max(worst, std::abs(lf - lg));
      }
    }
  }
  return worst;
}

TEST(Poisson, SourceEqualToDestinationGivesTheDestination) {
  const cv::Mat image = RandomImage(120, 90, 0, 255, 10);
  const cv::Mat mask = TwoBlobs(120, 90);
  for (const PoissonOptions& options : AllOptions()) {
    cv::Mat f, b;
    PoissonBlendFloat(options, image, image, mask, &f);
    PoissonBlend(options, image, image, mask, &b);
    EXPECT_LT(MaxAbsDiff(f, image), 1e-3) << options.ToJson().dump();
    EXPECT_EQ(MaxAbsDiff(b, image), 0) << options.ToJson().dump();
  }
}

TEST(Poisson, SolvesTheDiscreteEquationAndKeepsTheOutside) {
  const cv::Mat source = RandomImage(120, 90, 0, 255, 11);
  const cv::Mat destination = RandomImage(120, 90, 0, 255, 12);
  const cv::Mat mask = TwoBlobs(120, 90);
  for (const PoissonOptions& options : AllOptions()) {
    SCOPED_TRACE(options.ToJson().dump());
    const PoissonBorder border = options.border;
    cv::Mat f;
    const PoissonSummary summary = PoissonBlendFloat(options, source, destination, mask, &f);
    ASSERT_EQ(f.type(), CV_32FC3);
    cv::Mat solved = mask.clone();
    if (border == PoissonBorder::kDestination) {
      cv::rectangle(solved, cv::Rect(0, 0, solved.cols, solved.rows), cv::Scalar(0), 1);
    }
    EXPECT_EQ(summary.num_unknowns, cv::countNonZero(solved));
    // Outside Ω, including the ring that carries the Dirichlet values: the destination, exactly.
    EXPECT_EQ(MaxAbsDiff(f, destination, solved == 0), 0);
    // Inside: the Laplacian of the result is the source's.
    EXPECT_LT(MaxEquationResidual(f, ToFloat(source), solved), 1e-3);
    // The blend is not the source: the seams were moved.
    EXPECT_GT(MaxAbsDiff(f, source, solved), 1);
    // The 8-bit variant is the float result rounded and clamped.
    cv::Mat b, rounded;
    PoissonBlend(options, source, destination, mask, &b);
    f.convertTo(rounded, CV_8UC3);
    EXPECT_EQ(MaxAbsDiff(b, rounded), 0);
  }
}

TEST(Poisson, ConstantOffsetsPerComponentAreRemoved) {
  const cv::Mat destination = RandomImage(120, 90, 40, 200, 13);
  const cv::Mat mask = TwoBlobs(120, 90);
  // Source: +30 on the left half (the border disc), -25 on the right half (the ellipse).
  cv::Mat source = destination.clone();
  source.colRange(0, 60) += cv::Scalar::all(30);
  source.colRange(60, 120) -= cv::Scalar::all(25);
  for (const PoissonOptions& options : AllOptions()) {
    cv::Mat f, b;
    PoissonBlendFloat(options, source, destination, mask, &f);
    PoissonBlend(options, source, destination, mask, &b);
    EXPECT_LT(MaxAbsDiff(f, destination), 1e-3) << options.ToJson().dump();
    EXPECT_EQ(MaxAbsDiff(b, destination), 0) << options.ToJson().dump();
  }
}

TEST(Poisson, LinearRampsAreRemovedAndHarmonicFieldsInterpolated) {
  const int width = 100, height = 80;
  cv::Mat destination = ToFloat(RandomImage(width, height, 0, 255, 14));
  cv::Mat ramp_x(height, width, CV_32FC3), ramp_y(height, width, CV_32FC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      ramp_x.at<cv::Vec3f>(y, x) = cv::Vec3f(0.7f * x + 3, -0.4f * x, 1.1f * x - 20);
      ramp_y.at<cv::Vec3f>(y, x) = cv::Vec3f(0.5f * y, 2.0f * y + 7, -0.3f * y);
    }
  }
  // Interior region: every linear ramp is harmonic, so adding one to the source changes nothing.
  cv::Mat interior = cv::Mat::zeros(height, width, CV_8U);
  cv::circle(interior, cv::Point(50, 40), 25, cv::Scalar(1), cv::FILLED);
  cv::Mat left = cv::Mat::zeros(height, width, CV_8U);
  cv::circle(left, cv::Point(0, 40), 30, cv::Scalar(1), cv::FILLED);
  const cv::Mat flat(height, width, CV_32FC3, cv::Scalar::all(17));
  for (PoissonSolver solver : {PoissonSolver::kMultigrid, PoissonSolver::kDirect}) {
    SCOPED_TRACE(ToString(solver));
    PoissonOptions options;
    options.solver = solver;
    cv::Mat f;
    PoissonBlendFloat(options, destination + ramp_x + ramp_y, destination, interior, &f);
    EXPECT_LT(MaxAbsDiff(f, destination), 1e-3);
    // A region on the left border (Neumann): a ramp along the border is still removed.
    PoissonBlendFloat(options, destination + ramp_y, destination, left, &f);
    EXPECT_LT(MaxAbsDiff(f, destination), 1e-3);
    // Membrane interpolation: a flat source over a ramp destination reproduces the ramp.
    PoissonBlendFloat(options, flat, ramp_x + ramp_y, interior, &f);
    EXPECT_LT(MaxAbsDiff(f, ramp_x + ramp_y), 1e-3);
  }
}

TEST(Poisson, WholeImageAndEmptyRegions) {
  const cv::Mat destination = RandomImage(40, 30, 20, 200, 15);
  const cv::Mat source = destination + cv::Scalar::all(10);
  cv::Mat f;
  // Whole image, Neumann: no Dirichlet values, the source shifted to the destination's mean.
  const cv::Mat all(destination.size(), CV_8U, cv::Scalar(1));
  PoissonBlendFloat({}, source, destination, all, &f);
  EXPECT_LT(MaxAbsDiff(f, destination), 1e-3);
  // Whole image, destination border: the border ring pins the rest.
  PoissonBlendFloat({PoissonBorder::kDestination}, source, destination, all, &f);
  EXPECT_LT(MaxAbsDiff(f, destination), 1e-3);
  // Empty region: the destination; `result` may be the destination itself.
  cv::Mat result = destination.clone();
  const PoissonSummary summary =
      PoissonBlend({}, source, result, cv::Mat::zeros(destination.size(), CV_8U), &result);
  EXPECT_EQ(summary.num_unknowns, 0);
  EXPECT_EQ(MaxAbsDiff(result, destination), 0);
}

TEST(Poisson, BadInputsThrow) {
  const cv::Mat image = RandomImage(40, 30, 0, 255, 16);
  const cv::Mat mask(image.size(), CV_8U, cv::Scalar(1));
  cv::Mat out;
  EXPECT_THROW(PoissonBlend({}, RandomImage(41, 30, 0, 255, 1), image, mask, &out), InputError);
  EXPECT_THROW(PoissonBlend({}, ToFloat(image), image, mask, &out), InputError);
  EXPECT_THROW(PoissonBlend({}, image, image, cv::Mat(30, 41, CV_8U), &out), InputError);
  EXPECT_THROW(PoissonBlend({}, image, image, cv::Mat(image.size(), CV_32F), &out), InputError);
  cv::Mat gray(image.size(), CV_8U, cv::Scalar(0));
  EXPECT_THROW(PoissonBlend({}, gray, gray, mask, &out), InputError);
  EXPECT_THROW(PoissonBlend({}, cv::Mat(), cv::Mat(), cv::Mat(), &out), InputError);
  EXPECT_EQ(PoissonBorderFromString("Destination"), PoissonBorder::kDestination);
  EXPECT_THROW(PoissonBorderFromString("dirichlet"), InputError);
}

// A free boundary does not pin the result: a strip between a destination of 100 on the left and
// 200 on the right, with a flat source, is the linear ramp between them; with the right-hand ring
// free it is 100 throughout. A component whose every outside neighbour is free keeps them fixed
// (the ramp again) rather than having no solution.
TEST(Poisson, FreeBoundaryFollowsTheSourceInsteadOfTheDestination) {
  constexpr int kW = 10, kH = 3;
  cv::Mat destination(kH, kW, CV_32FC3, cv::Scalar::all(0));
  destination.colRange(0, 2).setTo(cv::Scalar::all(100));
  destination.colRange(8, 10).setTo(cv::Scalar::all(200));
  const cv::Mat source(kH, kW, CV_32FC3, cv::Scalar::all(7));
  cv::Mat region = cv::Mat::zeros(kH, kW, CV_8U);
  region.colRange(2, 8).setTo(255);
  cv::Mat right = cv::Mat::zeros(kH, kW, CV_8U), both = right.clone();
  right.col(8).setTo(255);
  both.col(1).setTo(255);
  both.col(8).setTo(255);
  for (const PoissonOptions& options : AllOptions()) {
    // Under kDestination the strip's pixels on the top and bottom rows would be fixed too.
    if (options.border != PoissonBorder::kNeumann) continue;
    SCOPED_TRACE(options.ToJson().dump());
    cv::Mat pinned, freed, unpinned;
    PoissonBlendFloat(options, source, destination, region, &pinned);
    PoissonBlendFloat(options, source, destination, region, &freed, right);
    PoissonBlendFloat(options, source, destination, region, &unpinned, both);
    const double tolerance = options.solver == PoissonSolver::kDirect ? 1e-4 : 0.05;  // float results
    for (int y = 0; y < kH; ++y) {
      for (int x = 2; x < 8; ++x) {
        // The ramp from 100 at x = 1 to 200 at x = 8.
        EXPECT_NEAR(pinned.at<cv::Vec3f>(y, x)[0], 100 + 100.0 * (x - 1) / 7, tolerance) << x;
        EXPECT_NEAR(freed.at<cv::Vec3f>(y, x)[1], 100, tolerance) << x;
        EXPECT_NEAR(unpinned.at<cv::Vec3f>(y, x)[2], pinned.at<cv::Vec3f>(y, x)[2], tolerance) << x;
      }
    }
    EXPECT_EQ(MaxAbsDiff(freed.colRange(8, 10), destination.colRange(8, 10)), 0);
  }
  cv::Mat out;
  EXPECT_THROW(PoissonBlend({}, source, destination, region, &out, cv::Mat(kH, kW + 1, CV_8U)), InputError);
}

TEST(Poisson, MultigridAgreesWithTheDirectReference) {
  const cv::Mat source = RandomImage(160, 120, 0, 255, 19);
  const cv::Mat destination = RandomImage(160, 120, 0, 255, 20);
  const cv::Mat mask = TwoBlobs(160, 120);
  for (PoissonBorder border : {PoissonBorder::kNeumann, PoissonBorder::kDestination}) {
    PoissonOptions direct{border};
    direct.solver = PoissonSolver::kDirect;
    PoissonOptions multigrid{border};
    multigrid.solver = PoissonSolver::kMultigrid;
    cv::Mat f_direct, f_multigrid;
    PoissonBlendFloat(direct, source, destination, mask, &f_direct);
    const PoissonSummary s = PoissonBlendFloat(multigrid, source, destination, mask, &f_multigrid);
    EXPECT_TRUE(s.converged) << s.ToJson().dump();
    EXPECT_LE(s.residual, multigrid.tolerance);
    EXPECT_LT(MaxAbsDiff(f_direct, f_multigrid), 1e-2) << ToString(border);
    if (border == PoissonBorder::kNeumann) {
      EXPECT_LT(MaxEquationResidual(f_multigrid, ToFloat(source), mask), 1e-3);
    }
  }
  PoissonOptions bad;
  bad.tolerance = 0;
  cv::Mat out;
  EXPECT_THROW(PoissonBlend(bad, source, destination, mask, &out), InputError);
}

// Solve times for synthesis-sized holes in a 640x480 frame; printed, not asserted.
TEST(Poisson, ReportsSolveTimes) {
  const cv::Mat source = RandomImage(640, 480, 0, 255, 17);
  const cv::Mat destination = RandomImage(640, 480, 0, 255, 18);
  struct Case {
    const char* name;
    cv::Mat mask;
  };
  std::vector<Case> cases;
  for (int radius : {30, 62, 126}) {
    cv::Mat mask = cv::Mat::zeros(480, 640, CV_8U);
    cv::circle(mask, cv::Point(320, 240), radius, cv::Scalar(1), cv::FILLED);
    cases.push_back({"disc", mask});
  }
  // A silhouette-like sliver: a thick curved band.
  cv::Mat band = cv::Mat::zeros(480, 640, CV_8U);
  cv::ellipse(band, cv::Point(320, 240), cv::Size(220, 200), 0, 0, 300, cv::Scalar(1), 40);
  cases.push_back({"band", band});
  for (const Case& c : cases) {
    cv::Mat result;
    for (PoissonSolver solver : {PoissonSolver::kMultigrid, PoissonSolver::kDirect}) {
      PoissonOptions options;
      options.solver = solver;
      PoissonSummary s;
      double best_setup = 1e30, best_solve = 1e30;
      for (int repeat = 0; repeat < 3; ++repeat) {
        s = PoissonBlend(options, source, destination, c.mask, &result);
        best_setup = std::min(best_setup, s.setup_ms);
        best_solve = std::min(best_solve, s.solve_ms);
      }
      std::printf("[ timing   ] Poisson %-9s %-4s %6d px: setup %.1f ms, solve %.1f ms "
                  "(%d iterations, residual %.1e)\n", ToString(solver).c_str(), c.name,
                  s.num_unknowns, best_setup, best_solve, s.iterations, s.residual);
      EXPECT_GT(s.num_unknowns, 0);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Nearest pixel of the same label

// A missing pixel takes the colour of the nearest valid pixel of its own label, however much
// nearer another label's pixels are; a label without a valid pixel takes the nearest of any.
TEST(NearestPixel, FillTakesTheNearestPixelOfTheSameLabel) {
  const int w = 20, h = 10;
  const cv::Vec3b red(0, 0, 255), blue(255, 0, 0), unset(7, 7, 7);
  cv::Mat image(h, w, CV_8UC3, unset), valid = cv::Mat::zeros(h, w, CV_8UC1), missing = valid.clone();
  cv::Mat labels(h, w, CV_8UC1, cv::Scalar(1));
  labels.colRange(10, w).setTo(2);
  // Label 1 (left half) valid and red; label 2 valid only in the last column, blue; the rest of
  // label 2 missing. One pixel inside the left half has label 3, which no valid pixel has.
  image.colRange(0, 10).setTo(red);
  valid.colRange(0, 10).setTo(255);
  image.col(w - 1).setTo(blue);
  valid.col(w - 1).setTo(255);
  missing.colRange(10, w - 1).setTo(255);
  labels.at<uint8_t>(5, 4) = 3;
  valid.at<uint8_t>(5, 4) = 0;
  missing.at<uint8_t>(5, 4) = 255;
  image.at<cv::Vec3b>(5, 4) = unset;
  const cv::Mat before = image.clone();
  FillFromNearestOfSameLabel(valid, missing, labels, &image);
  for (int y = 0; y < h; ++y) {
    for (int x = 10; x < w - 1; ++x) EXPECT_EQ(image.at<cv::Vec3b>(y, x), blue) << x << ", " << y;
  }
  EXPECT_EQ(image.at<cv::Vec3b>(5, 4), red);
  EXPECT_EQ(MaxAbsDiff(image, before, valid), 0) << "a valid pixel changed";
}

}  // namespace
}  // namespace vbc
