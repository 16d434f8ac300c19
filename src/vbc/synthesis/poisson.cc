#include "vbc/synthesis/poisson.h"

#include <Eigen/Core>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <opencv2/imgproc.hpp>

#include <vector>

#include "vbc/util/exception.h"
#include "vbc/util/strings.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace {

void CheckInputs(const cv::Mat& source, const cv::Mat& destination, const cv::Mat& region_mask) {
  if (destination.empty() || (destination.type() != CV_8UC3 && destination.type() != CV_32FC3)) {
    VBC_THROW_INPUT("PoissonBlend: destination must be a non-empty CV_8UC3 or CV_32FC3 image, got "
                    "type {} ({}x{})", destination.type(), destination.cols, destination.rows);
  }
  if (source.type() != destination.type() || source.size() != destination.size()) {
    VBC_THROW_INPUT("PoissonBlend: source (type {}, {}x{}) must match the destination (type {}, "
                    "{}x{})", source.type(), source.cols, source.rows, destination.type(),
                    destination.cols, destination.rows);
  }
  if (region_mask.type() != CV_8UC1 || region_mask.size() != destination.size()) {
    VBC_THROW_INPUT("PoissonBlend: region mask must be CV_8U of {}x{}, got type {} ({}x{})",
                    destination.cols, destination.rows, region_mask.type(), region_mask.cols,
                    region_mask.rows);
  }
}

// Ω after the border rule, and its bounding box.
cv::Mat RegionOf(const PoissonOptions& options, const cv::Mat& region_mask, cv::Rect* box) {
  cv::Mat region = region_mask != 0;
  if (options.border == PoissonBorder::kDestination && region.rows > 0) {
    region.row(0).setTo(0);
    region.row(region.rows - 1).setTo(0);
    region.col(0).setTo(0);
    region.col(region.cols - 1).setTo(0);
  }
  *box = cv::boundingRect(region);
  return region;
}

}  // namespace

std::string ToString(PoissonBorder border) {
  switch (border) {
    case PoissonBorder::kNeumann: return "neumann";
    case PoissonBorder::kDestination: return "destination";
  }
  return "unknown";
}

PoissonBorder PoissonBorderFromString(std::string_view name, const std::string& source) {
  const std::string lower = ToLower(name);
  for (PoissonBorder border : {PoissonBorder::kNeumann, PoissonBorder::kDestination}) {
    if (lower == ToString(border)) return border;
  }
  throw InputError(source, "",
                   fmt::format("unknown border '{}'; accepted: neumann, destination", name));
}

Json PoissonOptions::ToJson() const { return {{"border", ToString(border)}}; }

Json PoissonSummary::ToJson() const {
  return {{"num_unknowns", num_unknowns},
          {"box", {box.x, box.y, box.width, box.height}},
          {"setup_ms", setup_ms},
          {"solve_ms", solve_ms}};
}

PoissonSummary PoissonBlendFloat(const PoissonOptions& options, const cv::Mat& source,
                                 const cv::Mat& destination, const cv::Mat& region_mask,
                                 cv::Mat* result) {
  VBC_CHECK(result != nullptr);
  CheckInputs(source, destination, region_mask);
  Timer timer;
  PoissonSummary summary;
  cv::Mat g, out;  // source and result, CV_32FC3
  source.convertTo(g, CV_32FC3);
  destination.convertTo(out, CV_32FC3);  // a new buffer: `result` may alias the destination
  const cv::Mat region = RegionOf(options, region_mask, &summary.box);
  const int width = out.cols, height = out.rows;

  // Number the unknowns of the bounding box, row-major.
  const cv::Rect box = summary.box;
  std::vector<int> index(static_cast<size_t>(box.area()), -1);
  int n = 0;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const uchar* m = region.ptr<uchar>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (m[x] != 0) index[(y - box.y) * box.width + (x - box.x)] = n++;
    }
  }
  summary.num_unknowns = n;
  if (n == 0) {
    *result = out;
    return summary;
  }

  // The whole image under Neumann borders: no Dirichlet values, the source moved to the
  // destination's mean.
  if (n == width * height) {
    const cv::Scalar shift = cv::mean(out) - cv::mean(g);
    cv::add(g, shift, out);
    *result = out;
    summary.setup_ms = timer.ElapsedMs();
    return summary;
  }

  // Assemble: row p has |N(p)| on the diagonal, -1 per neighbour in Ω; the right-hand side holds
  // the guidance sum_q (g_p - g_q) plus the Dirichlet values of neighbours outside Ω.
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<size_t>(n) * 5);
  Eigen::MatrixX3d rhs(n, 3);
  constexpr int kDx[4] = {-1, 1, 0, 0};
  constexpr int kDy[4] = {0, 0, -1, 1};
  for (int y = box.y; y < box.y + box.height; ++y) {
    for (int x = box.x; x < box.x + box.width; ++x) {
      const int p = index[(y - box.y) * box.width + (x - box.x)];
      if (p < 0) continue;
      const cv::Vec3f& gp = g.at<cv::Vec3f>(y, x);
      Eigen::RowVector3d b = Eigen::RowVector3d::Zero();
      int degree = 0;
      for (int k = 0; k < 4; ++k) {
        const int qx = x + kDx[k], qy = y + kDy[k];
        if (qx < 0 || qy < 0 || qx >= width || qy >= height) continue;  // Neumann: no neighbour
        ++degree;
        const cv::Vec3f& gq = g.at<cv::Vec3f>(qy, qx);
        for (int c = 0; c < 3; ++c) b[c] += double(gp[c]) - double(gq[c]);
        const bool inside_box = box.contains(cv::Point(qx, qy));
        const int q = inside_box ? index[(qy - box.y) * box.width + (qx - box.x)] : -1;
        if (q >= 0) {
          triplets.emplace_back(p, q, -1.0);
        } else {
          const cv::Vec3f& fq = out.at<cv::Vec3f>(qy, qx);
          for (int c = 0; c < 3; ++c) b[c] += fq[c];
        }
      }
      triplets.emplace_back(p, p, double(degree));
      rhs.row(p) = b;
    }
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> solver;
  solver.compute(A);
  // Every component of Ω has a Dirichlet neighbour (Ω is not the whole image), so A is SPD.
  VBC_CHECK(solver.info() == Eigen::Success);
  summary.setup_ms = timer.ElapsedMs();

  // Solve the three channels and write them back.
  timer.Restart();
  const Eigen::MatrixX3d f = solver.solve(rhs);
  for (int y = box.y; y < box.y + box.height; ++y) {
    cv::Vec3f* row = out.ptr<cv::Vec3f>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      const int p = index[(y - box.y) * box.width + (x - box.x)];
      if (p < 0) continue;
      row[x] = cv::Vec3f(float(f(p, 0)), float(f(p, 1)), float(f(p, 2)));
    }
  }
  *result = out;
  summary.solve_ms = timer.ElapsedMs();
  return summary;
}

PoissonSummary PoissonBlend(const PoissonOptions& options, const cv::Mat& source,
                            const cv::Mat& destination, const cv::Mat& region_mask,
                            cv::Mat* result) {
  VBC_CHECK(result != nullptr);
  const int type = destination.type();
  cv::Mat blended;
  const PoissonSummary summary =
      PoissonBlendFloat(options, source, destination, region_mask, &blended);
  blended.convertTo(*result, type);  // rounds and saturates for CV_8UC3
  return summary;
}

}  // namespace vbc
