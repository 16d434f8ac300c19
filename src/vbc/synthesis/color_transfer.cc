#include "vbc/synthesis/color_transfer.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <vector>

#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace {

constexpr double kLevels = 255.0;
// Smallest eigenvalue of the (regularized) colour covariance, colours in [0, 1], below which the
// overlap does not determine A.
constexpr double kMinCovarianceEigenvalue = 1e-10;

void CheckImages(const cv::Mat& bgr, const cv::Mat& mask, const char* what) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    VBC_THROW_INPUT("{}: expected a non-empty CV_8UC3 image, got type {} ({}x{})", what,
                    bgr.type(), bgr.cols, bgr.rows);
  }
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != bgr.size())) {
    VBC_THROW_INPUT("{}: expected a CV_8U mask of {}x{}, got type {} ({}x{})", what, bgr.cols,
                    bgr.rows, mask.type(), mask.cols, mask.rows);
  }
}

Vec3d ToUnit(const cv::Vec3b& c) { return Vec3d(c[0], c[1], c[2]) / kLevels; }

// Weighted fit of A, b (colours in [0, 1]) in centred form:
//   A (C + lambda I) = X + lambda I,  b = t_mean - A s_mean,
// C the weighted covariance of s, X the weighted cross-covariance of t and s. Returns false when
// C + lambda I is singular (the overlap's colours are rank-deficient and lambda = 0).
bool SolveWeighted(const std::vector<Vec3d>& s, const std::vector<Vec3d>& t,
                   const std::vector<double>& w, double lambda, Mat3d* A, Vec3d* b) {
  double total = 0;
  Vec3d s_mean = Vec3d::Zero(), t_mean = Vec3d::Zero();
  for (size_t i = 0; i < s.size(); ++i) {
    total += w[i];
    s_mean += w[i] * s[i];
    t_mean += w[i] * t[i];
  }
  if (total <= 0) return false;
  s_mean /= total;
  t_mean /= total;
  Mat3d C = Mat3d::Zero(), X = Mat3d::Zero();
  for (size_t i = 0; i < s.size(); ++i) {
    const Vec3d ds = s[i] - s_mean;
    C.noalias() += w[i] * ds * ds.transpose();
    X.noalias() += w[i] * (t[i] - t_mean) * ds.transpose();
  }
  C = C / total + lambda * Mat3d::Identity();
  X = X / total + lambda * Mat3d::Identity();
  const Eigen::SelfAdjointEigenSolver<Mat3d> eig(C, Eigen::EigenvaluesOnly);
  if (eig.eigenvalues()(0) < kMinCovarianceEigenvalue) {
    *A = Mat3d::Identity();
    *b = t_mean - s_mean;
    return false;
  }
  // A C = X  <=>  C A^T = X^T (C symmetric).
  *A = C.ldlt().solve(X.transpose()).transpose();
  *b = t_mean - *A * s_mean;
  return true;
}

}  // namespace

cv::Vec3b ColorTransform::Apply(const cv::Vec3b& color) const {
  const Vec3d c = Apply(Vec3d(color[0], color[1], color[2]));
  return cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                   cv::saturate_cast<uchar>(c[2]));
}

void ColorTransform::ApplyInPlace(const cv::Mat& mask, cv::Mat* bgr) const {
  VBC_CHECK(bgr != nullptr);
  CheckImages(*bgr, mask, "ColorTransform::ApplyInPlace");
  const Mat3f Af = A.cast<float>();
  const Vec3f bf = b.cast<float>();
  ParallelForRange(bgr->rows, 16, [&](int64_t row_begin, int64_t row_end) {
    for (int y = static_cast<int>(row_begin); y < row_end; ++y) {
      cv::Vec3b* row = bgr->ptr<cv::Vec3b>(y);
      const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(y);
      for (int x = 0; x < bgr->cols; ++x) {
        if (m != nullptr && m[x] == 0) continue;
        const Vec3f c = Af * Vec3f(row[x][0], row[x][1], row[x][2]) + bf;
        row[x] = cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                           cv::saturate_cast<uchar>(c[2]));
      }
    }
  });
}

bool ColorTransform::IsIdentity(double tolerance) const {
  return (A - Mat3d::Identity()).cwiseAbs().maxCoeff() <= tolerance &&
         b.cwiseAbs().maxCoeff() <= tolerance * kLevels;
}

Json ColorTransform::ToJson() const {
  Json rows = Json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({A(r, 0), A(r, 1), A(r, 2)});
  return {{"A", rows}, {"b", {b[0], b[1], b[2]}}};
}

ColorTransform ColorTransformFromJson(const Json& json, const std::string& source) {
  const auto rows = GetJsonField<std::vector<std::vector<double>>>(json, "A", source);
  const auto offset = GetJsonField<std::vector<double>>(json, "b", source);
  if (rows.size() != 3 || offset.size() != 3) {
    throw InputError(source, "", "colour transform: expected A 3x3 and b of 3 values");
  }
  ColorTransform transform;
  for (int r = 0; r < 3; ++r) {
    if (rows[r].size() != 3) throw InputError(source, "field 'A'", "expected 3x3 values");
    for (int c = 0; c < 3; ++c) transform.A(r, c) = rows[r][c];
    transform.b[r] = offset[r];
  }
  return transform;
}

std::string ToString(ColorFitLoss loss) {
  switch (loss) {
    case ColorFitLoss::kLeastSquares: return "least_squares";
    case ColorFitLoss::kHuber: return "huber";
    case ColorFitLoss::kTukey: return "tukey";
  }
  return "unknown";
}

ColorFitLoss ColorFitLossFromString(std::string_view name, const std::string& source) {
  const std::string lower = ToLower(name);
  for (ColorFitLoss loss : {ColorFitLoss::kLeastSquares, ColorFitLoss::kHuber, ColorFitLoss::kTukey}) {
    if (lower == ToString(loss)) return loss;
  }
  throw InputError(source, "", fmt::format("unknown colour fit loss '{}'; accepted: "
                                           "least_squares, huber, tukey", name));
}

void ColorFitOptions::Check() const {
  if (min_pixels < 4) VBC_THROW_INPUT("ColorFitOptions.min_pixels = {}: must be >= 4", min_pixels);
  if (!(ridge_lambda >= 0)) {
    VBC_THROW_INPUT("ColorFitOptions.ridge_lambda = {}: must be >= 0", ridge_lambda);
  }
  if (robust_iterations < 0) {
    VBC_THROW_INPUT("ColorFitOptions.robust_iterations = {}: must be >= 0", robust_iterations);
  }
  if (!(robust_threshold_sigmas > 0)) {
    VBC_THROW_INPUT("ColorFitOptions.robust_threshold_sigmas = {}: must be > 0",
                    robust_threshold_sigmas);
  }
  if (!(min_robust_threshold > 0)) {
    VBC_THROW_INPUT("ColorFitOptions.min_robust_threshold = {}: must be > 0",
                    min_robust_threshold);
  }
}

Json ColorFitOptions::ToJson() const {
  return {{"min_pixels", min_pixels},
          {"ridge_lambda", ridge_lambda},
          {"loss", ToString(loss)},
          {"robust_iterations", robust_iterations},
          {"robust_threshold_sigmas", robust_threshold_sigmas},
          {"min_robust_threshold", min_robust_threshold}};
}

Json ColorFitSummary::ToJson() const {
  return {{"transform", transform.ToJson()}, {"fitted", fitted},
          {"note", note},                    {"num_pixels", num_pixels},
          {"iterations", iterations},        {"rms_before", rms_before},
          {"rms_after", rms_after},          {"inlier_fraction", inlier_fraction}};
}

ColorFitSummary FitColorTransform(const ColorFitOptions& options, const cv::Mat& source_bgr,
                                  const cv::Mat& target_bgr, const cv::Mat& overlap_mask) {
  options.Check();
  CheckImages(source_bgr, cv::Mat(), "FitColorTransform: source");
  CheckImages(target_bgr, cv::Mat(), "FitColorTransform: target");
  if (target_bgr.size() != source_bgr.size()) {
    VBC_THROW_INPUT("FitColorTransform: target is {}x{}, source {}x{}", target_bgr.cols,
                    target_bgr.rows, source_bgr.cols, source_bgr.rows);
  }
  if (overlap_mask.empty()) VBC_THROW_INPUT("FitColorTransform: empty overlap mask");
  CheckImages(source_bgr, overlap_mask, "FitColorTransform: overlap mask");

  // Gather the overlap's colours, in [0, 1].
  std::vector<Vec3d> s, t;
  for (int y = 0; y < source_bgr.rows; ++y) {
    const cv::Vec3b* src = source_bgr.ptr<cv::Vec3b>(y);
    const cv::Vec3b* dst = target_bgr.ptr<cv::Vec3b>(y);
    const uchar* m = overlap_mask.ptr<uchar>(y);
    for (int x = 0; x < source_bgr.cols; ++x) {
      if (m[x] == 0) continue;
      s.push_back(ToUnit(src[x]));
      t.push_back(ToUnit(dst[x]));
    }
  }
  ColorFitSummary summary;
  summary.num_pixels = static_cast<int>(s.size());
  const size_t n = s.size();
  auto rms = [&](const Mat3d& A, const Vec3d& b) {
    double sum = 0;
    for (size_t i = 0; i < n; ++i) sum += (A * s[i] + b - t[i]).squaredNorm();
    return n == 0 ? 0.0 : kLevels * std::sqrt(sum / static_cast<double>(n));
  };
  summary.rms_before = rms(Mat3d::Identity(), Vec3d::Zero());
  summary.rms_after = summary.rms_before;
  if (summary.num_pixels < options.min_pixels) {
    summary.note = fmt::format("{} overlap pixels, fewer than min_pixels = {}: identity",
                               summary.num_pixels, options.min_pixels);
    return summary;
  }

  // First fit with unit weights, then IRLS.
  std::vector<double> w(n, 1.0), residual(n), sorted(n);
  Mat3d A;
  Vec3d b;
  bool full = SolveWeighted(s, t, w, options.ridge_lambda, &A, &b);
  summary.iterations = 1;
  const int reweights = options.loss == ColorFitLoss::kLeastSquares ? 0 : options.robust_iterations;
  for (int iteration = 0; iteration < reweights && full; ++iteration) {
    // Residuals in colour levels and the threshold k from their median.
    for (size_t i = 0; i < n; ++i) residual[i] = kLevels * (A * s[i] + b - t[i]).norm();
    sorted = residual;
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    const double k = std::max(options.min_robust_threshold,
                              options.robust_threshold_sigmas * 1.4826 * sorted[n / 2]);
    int supported = 0;
    for (size_t i = 0; i < n; ++i) {
      const double r = residual[i];
      if (options.loss == ColorFitLoss::kHuber) {
        w[i] = r <= k ? 1.0 : k / r;
      } else {
        const double u = r / k;
        w[i] = u < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
      }
      supported += w[i] > 0;
    }
    if (supported < options.min_pixels) break;  // keep the previous fit
    Mat3d A_next;
    Vec3d b_next;
    if (!SolveWeighted(s, t, w, options.ridge_lambda, &A_next, &b_next)) break;
    A = A_next;
    b = b_next;
    ++summary.iterations;
  }
  if (reweights > 0) {
    summary.inlier_fraction =
        static_cast<double>(std::count_if(w.begin(), w.end(), [](double v) { return v >= 0.5; })) /
        static_cast<double>(n);
  }
  summary.transform.A = A;
  summary.transform.b = kLevels * b;
  summary.fitted = true;
  if (!full) summary.note = "overlap colours are rank-deficient: offset only (A = I)";
  summary.rms_after = rms(A, b);
  return summary;
}

}  // namespace vbc
