#include "vbc/synthesis/mls.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "vbc/util/exception.h"

namespace vbc {
namespace {

constexpr MlsKind kAllKinds[] = {MlsKind::kAffine, MlsKind::kSimilarity, MlsKind::kRigid};

MlsOptions Options(MlsKind kind, double alpha = 1.0, int grid_step = 8) {
  MlsOptions options;
  options.kind = kind;
  options.alpha = alpha;
  options.grid_step = grid_step;
  return options;
}

std::vector<Vec2d> RandomPoints(int n, double width, double height, std::mt19937* rng) {
  std::uniform_real_distribution<double> ux(0, width), uy(0, height);
  std::vector<Vec2d> points(n);
  for (Vec2d& p : points) p = Vec2d(ux(*rng), uy(*rng));
  return points;
}

template <typename F>
std::vector<Vec2d> Apply(const std::vector<Vec2d>& points, F f) {
  std::vector<Vec2d> out;
  for (const Vec2d& p : points) out.push_back(f(p));
  return out;
}

// A smooth field of ~10 px displacements varying over ~50 px (strain up to ~15%), scaled by
// `amplitude`.
Vec2d SmoothlyDisplaced(const Vec2d& p, double amplitude = 1.0) {
  return p + amplitude * Vec2d(8 * std::sin(p.y() / 60) + 5, 6 * std::cos(p.x() / 50) - 3);
}

// The paper's formulas written out literally (row vectors, the A_i matrices of eq. 6), two
// passes, as an independent check of the one-pass complex form in mls.cc.
Vec2d PaperMls(MlsKind kind, double alpha, const std::vector<Vec2d>& p,
               const std::vector<Vec2d>& q, const Vec2d& v) {
  using Row = Eigen::RowVector2d;
  const auto perp = [](const Row& r) { return Row(-r.y(), r.x()); };
  std::vector<double> w(p.size());
  double sum_w = 0;
  Row p_star = Row::Zero(), q_star = Row::Zero();
  for (size_t i = 0; i < p.size(); ++i) {
    w[i] = 1.0 / std::pow((p[i] - v).squaredNorm(), alpha);
    sum_w += w[i];
    p_star += w[i] * p[i].transpose();
    q_star += w[i] * q[i].transpose();
  }
  p_star /= sum_w;
  q_star /= sum_w;
  const Row vp = v.transpose() - p_star;
  if (kind == MlsKind::kAffine) {
    Eigen::Matrix2d pp = Eigen::Matrix2d::Zero(), pq = Eigen::Matrix2d::Zero();
    for (size_t i = 0; i < p.size(); ++i) {
      const Row ph = p[i].transpose() - p_star, qh = q[i].transpose() - q_star;
      pp += ph.transpose() * w[i] * ph;
      pq += w[i] * ph.transpose() * qh;
    }
    return (vp * pp.inverse() * pq + q_star).transpose();
  }
  double mu_s = 0;
  Row f = Row::Zero();
  Eigen::Matrix2d right;
  right.row(0) = vp;
  right.row(1) = -perp(vp);
  for (size_t i = 0; i < p.size(); ++i) {
    const Row ph = p[i].transpose() - p_star, qh = q[i].transpose() - q_star;
    Eigen::Matrix2d left;
    left.row(0) = ph;
    left.row(1) = -perp(ph);
    f += qh * (w[i] * left * right.transpose());
    mu_s += w[i] * ph.squaredNorm();
  }
  if (kind == MlsKind::kSimilarity) return (f / mu_s + q_star).transpose();
  return (vp.norm() * f / f.norm() + q_star).transpose();
}

TEST(MlsKindTest, StringsRoundTrip) {
  for (MlsKind kind : kAllKinds) EXPECT_EQ(MlsKindFromString(ToString(kind)), kind);
  EXPECT_EQ(MlsKindFromString("Rigid"), MlsKind::kRigid);
  EXPECT_THROW(MlsKindFromString("projective"), InputError);
  try {
    MlsKindFromString("projective");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("affine, similarity, rigid"), std::string::npos);
  }
}

TEST(MlsOptionsTest, CheckRejectsOutOfRange) {
  EXPECT_NO_THROW(MlsOptions().Check());
  EXPECT_THROW(Options(MlsKind::kRigid, 0.0).Check(), InputError);
  EXPECT_THROW(Options(MlsKind::kRigid, std::nan("")).Check(), InputError);
  EXPECT_THROW(Options(MlsKind::kRigid, 9.0).Check(), InputError);
  EXPECT_THROW(Options(MlsKind::kRigid, 1.0, 0).Check(), InputError);
  EXPECT_THROW(Options(MlsKind::kRigid, 1.0, 257).Check(), InputError);
  MlsOptions options;
  options.max_interpolation_error = 0;
  EXPECT_THROW(options.Check(), InputError);
  options.max_interpolation_error = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(options.Check());
}

TEST(MlsDeformerTest, RejectsBadConstraints) {
  const std::vector<Vec2d> two = {Vec2d(1, 2), Vec2d(3, 4)};
  const std::vector<Vec2d> three = {Vec2d(1, 2), Vec2d(3, 4), Vec2d(5, 7)};
  EXPECT_THROW(MlsDeformer(MlsOptions(), two, three), InputError);
  EXPECT_THROW(MlsDeformer(MlsOptions(), {}, {}), InputError);
  std::vector<Vec2d> bad = two;
  bad[1].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(MlsDeformer(MlsOptions(), bad, two), InputError);
  EXPECT_THROW(MlsDeformer(MlsOptions(), two, bad), InputError);
  bad[1].y() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(MlsDeformer(MlsOptions(), two, bad), InputError);
  EXPECT_THROW(MlsDeformer(Options(MlsKind::kRigid, -1.0), two, two), InputError);
}

TEST(MlsDeformerTest, EqualConstraintsGiveIdentity) {
  std::mt19937 rng(1);
  const std::vector<Vec2d> p = RandomPoints(20, 640, 480, &rng);
  const std::vector<Vec2d> v = RandomPoints(200, 640, 480, &rng);
  for (MlsKind kind : kAllKinds) {
    for (double alpha : {0.5, 1.0, 2.0, 1.7}) {
      const MlsDeformer deformer(Options(kind, alpha), p, p);
      for (const Vec2d& x : v) {
        EXPECT_LT((deformer.Map(x) - x).norm(), 1e-9) << ToString(kind) << " alpha " << alpha;
      }
    }
  }
}

TEST(MlsDeformerTest, ReproducesTranslation) {
  std::mt19937 rng(2);
  const std::vector<Vec2d> p = RandomPoints(15, 640, 480, &rng);
  const Vec2d t(12.5, -7.25);
  const std::vector<Vec2d> q = Apply(p, [&](const Vec2d& x) { return Vec2d(x + t); });
  for (MlsKind kind : kAllKinds) {
    const MlsDeformer deformer(Options(kind), p, q);
    for (const Vec2d& x : RandomPoints(100, 640, 480, &rng)) {
      EXPECT_LT((deformer.Map(x) - (x + t)).norm(), 1e-9) << ToString(kind);
    }
  }
}

TEST(MlsDeformerTest, RigidAndSimilarityReproduceRotation) {
  std::mt19937 rng(3);
  const std::vector<Vec2d> p = RandomPoints(15, 640, 480, &rng);
  const Eigen::Rotation2Dd rotation(0.7);
  const Vec2d t(30, -20);
  const auto rigid = [&](const Vec2d& x) { return Vec2d(rotation * x + t); };
  const std::vector<Vec2d> q = Apply(p, rigid);
  for (MlsKind kind : kAllKinds) {  // affine contains rotations too
    const MlsDeformer deformer(Options(kind), p, q);
    for (const Vec2d& x : RandomPoints(100, 640, 480, &rng)) {
      EXPECT_LT((deformer.Map(x) - rigid(x)).norm(), 1e-8) << ToString(kind);
    }
  }
}

TEST(MlsDeformerTest, SimilarityAndAffineReproduceUniformScaling) {
  std::mt19937 rng(4);
  const std::vector<Vec2d> p = RandomPoints(15, 640, 480, &rng);
  const auto similarity = [](const Vec2d& x) {
    return Vec2d(1.6 * (Eigen::Rotation2Dd(-0.4) * x) + Vec2d(-50, 10));
  };
  const std::vector<Vec2d> q = Apply(p, similarity);
  for (MlsKind kind : {MlsKind::kSimilarity, MlsKind::kAffine}) {
    const MlsDeformer deformer(Options(kind), p, q);
    for (const Vec2d& x : RandomPoints(100, 640, 480, &rng)) {
      EXPECT_LT((deformer.Map(x) - similarity(x)).norm(), 1e-8) << ToString(kind);
    }
  }
  // Rigid cannot scale: it is not the similarity away from the constraints.
  const MlsDeformer rigid(Options(MlsKind::kRigid), p, q);
  double max_error = 0;
  for (const Vec2d& x : RandomPoints(100, 640, 480, &rng)) {
    max_error = std::max(max_error, (rigid.Map(x) - similarity(x)).norm());
  }
  EXPECT_GT(max_error, 1.0);
}

TEST(MlsDeformerTest, AffineReproducesGeneralAffineMap) {
  std::mt19937 rng(5);
  const std::vector<Vec2d> p = RandomPoints(12, 640, 480, &rng);
  Eigen::Matrix2d a;
  a << 1.3, 0.4, -0.2, 0.7;  // shear and non-uniform scale
  const auto affine = [&](const Vec2d& x) { return Vec2d(a * x + Vec2d(5, 40)); };
  const MlsDeformer deformer(Options(MlsKind::kAffine), p, Apply(p, affine));
  EXPECT_EQ(deformer.effective_kind(), MlsKind::kAffine);
  for (const Vec2d& x : RandomPoints(100, 640, 480, &rng)) {
    EXPECT_LT((deformer.Map(x) - affine(x)).norm(), 1e-8);
  }
}

TEST(MlsDeformerTest, InterpolatesConstraints) {
  std::mt19937 rng(6);
  const std::vector<Vec2d> p = RandomPoints(30, 640, 480, &rng);
  const std::vector<Vec2d> q = Apply(p, [](const Vec2d& x) { return SmoothlyDisplaced(x); });
  for (MlsKind kind : kAllKinds) {
    const MlsDeformer deformer(Options(kind), p, q);
    for (size_t i = 0; i < p.size(); ++i) {
      EXPECT_EQ(deformer.Map(p[i]), q[i]) << ToString(kind);
      // Continuous at p_i: a point 1e-4 px away maps within ~1e-3 px of q_i.
      EXPECT_LT((deformer.Map(p[i] + Vec2d(1e-4, -5e-5)) - q[i]).norm(), 1e-3) << ToString(kind);
    }
  }
}

TEST(MlsDeformerTest, MatchesThePapersFormulas) {
  std::mt19937 rng(7);
  const std::vector<Vec2d> p = RandomPoints(25, 640, 480, &rng);
  std::normal_distribution<double> noise(0, 15);
  const std::vector<Vec2d> q = Apply(p, [&](const Vec2d& x) -> Vec2d {
    return SmoothlyDisplaced(x) + Vec2d(noise(rng), noise(rng));
  });
  for (MlsKind kind : kAllKinds) {
    for (double alpha : {1.0, 2.0, 0.8}) {
      const MlsDeformer deformer(Options(kind, alpha), p, q);
      for (const Vec2d& x : RandomPoints(100, 640, 480, &rng)) {
        EXPECT_LT((deformer.Map(x) - PaperMls(kind, alpha, p, q, x)).norm(), 1e-8)
            << ToString(kind) << " alpha " << alpha;
      }
    }
  }
}

// Rigid MLS rotates v about the weighted centroids (paper eq. 8): |f(v) - q*| = |v - p*|. (Its
// Jacobian is not a rotation in general: p*, q* and the rotation all vary with v.)
TEST(MlsDeformerTest, RigidKeepsDistanceToWeightedCentroid) {
  std::mt19937 rng(8);
  const std::vector<Vec2d> p = RandomPoints(30, 640, 480, &rng);
  const std::vector<Vec2d> q = Apply(p, [](const Vec2d& x) { return SmoothlyDisplaced(x); });
  const MlsDeformer deformer(Options(MlsKind::kRigid), p, q);
  for (const Vec2d& v : RandomPoints(100, 640, 480, &rng)) {
    double sum_w = 0;
    Vec2d p_star = Vec2d::Zero(), q_star = Vec2d::Zero();
    for (size_t i = 0; i < p.size(); ++i) {
      const double w = 1.0 / (p[i] - v).squaredNorm();
      sum_w += w;
      p_star += w * p[i];
      q_star += w * q[i];
    }
    p_star /= sum_w;
    q_star /= sum_w;
    EXPECT_NEAR((deformer.Map(v) - q_star).norm(), (v - p_star).norm(), 1e-9);
  }
}

TEST(MlsDeformerTest, FewOrCollinearConstraints) {
  // One pair: a translation for every kind.
  for (MlsKind kind : kAllKinds) {
    const MlsDeformer deformer(Options(kind), {Vec2d(100, 100)}, {Vec2d(90, 130)});
    EXPECT_LT((deformer.Map(Vec2d(300, 20)) - Vec2d(290, 50)).norm(), 1e-9) << ToString(kind);
  }
  // Two pairs fix a similarity exactly; affine falls back to it.
  const std::vector<Vec2d> p = {Vec2d(100, 100), Vec2d(200, 150)};
  const auto similarity = [](const Vec2d& x) {
    return Vec2d(0.8 * (Eigen::Rotation2Dd(0.3) * x) + Vec2d(7, -3));
  };
  for (MlsKind kind : {MlsKind::kAffine, MlsKind::kSimilarity}) {
    const MlsDeformer deformer(Options(kind), p, Apply(p, similarity));
    EXPECT_EQ(deformer.effective_kind(), MlsKind::kSimilarity);
    EXPECT_LT((deformer.Map(Vec2d(37, 420)) - similarity(Vec2d(37, 420))).norm(), 1e-8);
  }
  // Collinear p: affine falls back to similarity and still interpolates.
  const std::vector<Vec2d> line = {Vec2d(0, 0), Vec2d(10, 20), Vec2d(30, 60), Vec2d(-5, -10)};
  const std::vector<Vec2d> q = {Vec2d(1, 0), Vec2d(12, 21), Vec2d(29, 64), Vec2d(-5, -8)};
  const MlsDeformer deformer(Options(MlsKind::kAffine), line, q);
  EXPECT_EQ(deformer.effective_kind(), MlsKind::kSimilarity);
  for (size_t i = 0; i < line.size(); ++i) EXPECT_EQ(deformer.Map(line[i]), q[i]);
  EXPECT_TRUE(deformer.Map(Vec2d(50, 3)).allFinite());
}

// The dense-map scene: a 320x240 target, an elliptic domain, 30 constraints inside it displaced
// smoothly, an `exact` band 3 px wide across the middle (a body-part boundary).
struct DenseScene {
  cv::Size size{320, 240};
  cv::Mat domain, exact;
  std::vector<Vec2d> p, q;

  explicit DenseScene(double amplitude = 0.5) {
    domain = cv::Mat::zeros(size, CV_8UC1);
    cv::ellipse(domain, cv::Point(160, 120), cv::Size(90, 110), 15, 0, 360, cv::Scalar(255), -1);
    exact = cv::Mat::zeros(size, CV_8UC1);
    cv::line(exact, cv::Point(0, 100), cv::Point(319, 140), cv::Scalar(1), 3);
    std::mt19937 rng(9);
    while (p.size() < 30) {
      const Vec2d x = RandomPoints(1, 320, 240, &rng)[0];
      if (domain.at<uint8_t>(static_cast<int>(x.y()), static_cast<int>(x.x()))) p.push_back(x);
    }
    q = Apply(p, [&](const Vec2d& x) { return SmoothlyDisplaced(x, amplitude); });
  }

  double DistanceToConstraints(int x, int y) const {
    double d = std::numeric_limits<double>::infinity();
    for (const Vec2d& pi : p) d = std::min(d, (pi - Vec2d(x, y)).norm());
    return d;
  }
};

TEST(MlsBackwardMapTest, GridMatchesReference) {
  const DenseScene scene;
  for (MlsKind kind : kAllKinds) {
    const MlsDeformer deformer(Options(kind), scene.p, scene.q);
    cv::Mat map, reference;
    MlsMapStats stats;
    MlsBackwardMap(deformer, scene.size, scene.domain, scene.exact, &map, &stats);
    MlsBackwardMapReference(deformer, scene.size, scene.domain, &reference);
    ASSERT_EQ(map.type(), CV_32FC2);
    ASSERT_EQ(map.size(), scene.size);

    int64_t in_domain = 0, exact = 0, compared = 0;
    double max_error = 0;
    for (int y = 0; y < scene.size.height; ++y) {
      for (int x = 0; x < scene.size.width; ++x) {
        const cv::Vec2f m = map.at<cv::Vec2f>(y, x), r = reference.at<cv::Vec2f>(y, x);
        if (!scene.domain.at<uint8_t>(y, x)) {
          ASSERT_EQ(m, cv::Vec2f(-1, -1));
          ASSERT_EQ(r, cv::Vec2f(-1, -1));
          continue;
        }
        ++in_domain;
        if (scene.exact.at<uint8_t>(y, x)) {
          ++exact;
          ASSERT_EQ(m, r) << "exact pixel " << x << ", " << y;
        } else if (scene.DistanceToConstraints(x, y) > 2 * deformer.options().grid_step) {
          ++compared;
          max_error = std::max(max_error, static_cast<double>(cv::norm(m - r)));
        }
      }
    }
    EXPECT_LT(max_error, 0.1) << ToString(kind);
    EXPECT_GT(compared, in_domain / 3) << ToString(kind);
    EXPECT_GT(exact, 500);
    EXPECT_EQ(stats.domain_pixels, in_domain);
    EXPECT_EQ(stats.exact_pixels, exact);
    EXPECT_EQ(stats.interpolated_pixels, in_domain - exact);
    // The grid is ~1/64 of the domain (plus a ring of cells on its outline).
    EXPECT_LT(stats.grid_nodes, in_domain / 40);
    RecordProperty(ToString(kind) + "_max_error_px", std::to_string(max_error));
  }
}

// Near a constraint f bends sharply (plain bilinear on the 8 px grid errs by ~0.5 px there, with
// 15% strain); refinement keeps every interpolated pixel near the tolerance.
TEST(MlsBackwardMapTest, RefinementBoundsTheErrorNearConstraints) {
  const DenseScene scene(1.0);
  for (const bool refine : {true, false}) {
    MlsOptions options = Options(MlsKind::kRigid);
    options.max_interpolation_error = refine ? 0.25 : std::numeric_limits<double>::infinity();
    const MlsDeformer deformer(options, scene.p, scene.q);
    cv::Mat map, reference;
    MlsMapStats stats;
    MlsBackwardMap(deformer, scene.size, scene.domain, cv::Mat(), &map, &stats);
    MlsBackwardMapReference(deformer, scene.size, scene.domain, &reference);
    const double max_error = cv::norm(map, reference, cv::NORM_INF);
    if (refine) {
      EXPECT_LT(max_error, 0.35);
      EXPECT_GT(stats.refinement_evaluations, stats.grid_nodes / 2);
    } else {
      EXPECT_GT(max_error, 0.35);
      EXPECT_EQ(stats.refinement_evaluations, 0);
    }
    RecordProperty(refine ? "refined_max_error_px" : "plain_max_error_px",
                   std::to_string(max_error));
  }
}

TEST(MlsBackwardMapTest, EmptyMasksMeanWholeImageNoExact) {
  const DenseScene scene;
  // A size that is no multiple of the grid step: the last cells are narrower.
  const cv::Size size(101, 37);
  const MlsDeformer deformer(Options(MlsKind::kRigid, 1.0, 8), scene.p, scene.q);
  cv::Mat map, reference;
  MlsMapStats stats;
  MlsBackwardMap(deformer, size, cv::Mat(), cv::Mat(), &map, &stats);
  MlsBackwardMapReference(deformer, size, cv::Mat(), &reference);
  EXPECT_EQ(stats.domain_pixels, size.area());
  EXPECT_EQ(stats.exact_pixels, 0);
  EXPECT_EQ(stats.grid_nodes, (101 / 8 + 2) * (37 / 8 + 2));
  // Grid nodes (and the last row and column) are exact.
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      if ((x % 8 == 0 || x == size.width - 1) && (y % 8 == 0 || y == size.height - 1)) {
        EXPECT_LT(cv::norm(map.at<cv::Vec2f>(y, x) - reference.at<cv::Vec2f>(y, x)), 1e-4);
      }
    }
  }
}

TEST(MlsBackwardMapTest, GridStepOneIsTheReference) {
  const DenseScene scene;
  const MlsDeformer deformer(Options(MlsKind::kSimilarity, 1.0, 1), scene.p, scene.q);
  cv::Mat map, reference;
  MlsBackwardMap(deformer, scene.size, scene.domain, cv::Mat(), &map);
  MlsBackwardMapReference(deformer, scene.size, scene.domain, &reference);
  EXPECT_LT(cv::norm(map, reference, cv::NORM_INF), 1e-4);
}

// Warping with the map is a translation of the image when the constraints are translated.
TEST(MlsBackwardMapTest, TranslationShiftsTheImage) {
  cv::Mat source(120, 160, CV_8UC1);
  cv::randu(source, 0, 256);
  std::mt19937 rng(10);
  const std::vector<Vec2d> p = RandomPoints(10, 160, 120, &rng);
  const std::vector<Vec2d> q = Apply(p, [](const Vec2d& x) { return Vec2d(x + Vec2d(5, 3)); });
  const MlsDeformer deformer(MlsOptions(), p, q);
  cv::Mat map, target;
  MlsBackwardMap(deformer, source.size(), cv::Mat(), cv::Mat(), &map);
  cv::remap(source, target, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  const cv::Rect inside(0, 0, 160 - 5, 120 - 3);
  EXPECT_EQ(cv::norm(target(inside), source(inside + cv::Point(5, 3)), cv::NORM_INF), 0);
}

TEST(MlsBackwardMapTest, RejectsBadMasks) {
  const MlsDeformer deformer(MlsOptions(), {Vec2d(1, 1)}, {Vec2d(2, 2)});
  cv::Mat map;
  const cv::Size size(64, 48);
  EXPECT_THROW(MlsBackwardMap(deformer, size, cv::Mat::ones(48, 63, CV_8UC1), cv::Mat(), &map),
               InputError);
  EXPECT_THROW(MlsBackwardMap(deformer, size, cv::Mat(), cv::Mat::ones(48, 64, CV_32FC1), &map),
               InputError);
  EXPECT_THROW(MlsBackwardMap(deformer, cv::Size(0, 10), cv::Mat(), cv::Mat(), &map), InputError);
  EXPECT_THROW(MlsBackwardMapReference(deformer, size, cv::Mat::ones(10, 10, CV_8UC1), &map),
               InputError);
}

}  // namespace
}  // namespace vbc
