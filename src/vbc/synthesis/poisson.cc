#include "vbc/synthesis/poisson.h"

#include <Eigen/Core>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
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

// ---------------------------------------------------------------------------------------------
// Multigrid-preconditioned conjugate gradients on the bounding-box grid.
//
// A level is a 5-point operator with variable coefficients on a w x h grid:
//   (A u)_i = diag_i u_i - ex_i u_{i+1} - ex_{i-1} u_{i-1} - ey_i u_{i+w} - ey_{i-w} u_{i-w},
// cells with diag_i = 0 are not unknowns. Level 0 is the Poisson matrix (diag = |N(p)|, couplings 1
// between neighbours in Ω). Level l+1 aggregates 2x2 cells: A_{l+1} = P^T A_l P with P piecewise
// constant, which is again a 5-point operator and stays SPD.
struct GridLevel {
  int w = 0, h = 0;
  std::vector<double> diag, ex, ey;
  std::vector<double> x, b, r;  // V-cycle scratch
};

void ApplyLevel(const GridLevel& L, const double* u, double* out) {
  for (int y = 0; y < L.h; ++y) {
    for (int x = 0; x < L.w; ++x) {
      const int i = y * L.w + x;
      if (L.diag[i] == 0) {
        out[i] = 0;
        continue;
      }
      double v = L.diag[i] * u[i];
      if (x + 1 < L.w) v -= L.ex[i] * u[i + 1];
      if (x > 0) v -= L.ex[i - 1] * u[i - 1];
      if (y + 1 < L.h) v -= L.ey[i] * u[i + L.w];
      if (y > 0) v -= L.ey[i - L.w] * u[i - L.w];
      out[i] = v;
    }
  }
}

// One Gauss-Seidel sweep, forward or backward (the pair is symmetric).
inline void RelaxCell(const GridLevel& L, const double* b, double* u, int x, int y) {
  const int i = y * L.w + x;
  if (L.diag[i] == 0) return;
  double v = b[i];
  if (x + 1 < L.w) v += L.ex[i] * u[i + 1];
  if (x > 0) v += L.ex[i - 1] * u[i - 1];
  if (y + 1 < L.h) v += L.ey[i] * u[i + L.w];
  if (y > 0) v += L.ey[i - L.w] * u[i - L.w];
  u[i] = v / L.diag[i];
}

void GaussSeidel(const GridLevel& L, const double* b, double* u, bool forward) {
  if (forward) {
    for (int y = 0; y < L.h; ++y)
      for (int x = 0; x < L.w; ++x) RelaxCell(L, b, u, x, y);
  } else {
    for (int y = L.h - 1; y >= 0; --y)
      for (int x = L.w - 1; x >= 0; --x) RelaxCell(L, b, u, x, y);
  }
}

GridLevel Coarsen(const GridLevel& F) {
  GridLevel C;
  C.w = (F.w + 1) / 2;
  C.h = (F.h + 1) / 2;
  const size_t n = static_cast<size_t>(C.w) * C.h;
  C.diag.assign(n, 0);
  C.ex.assign(n, 0);
  C.ey.assign(n, 0);
  for (int y = 0; y < F.h; ++y) {
    for (int x = 0; x < F.w; ++x) {
      const int i = y * F.w + x;
      const int I = (y / 2) * C.w + x / 2;
      C.diag[I] += F.diag[i];
      // Edge to the right: inside the aggregate it cancels twice from the diagonal, across it
      // couples the aggregates.
      if (x + 1 < F.w && F.ex[i] != 0) {
        if ((x + 1) / 2 == x / 2) C.diag[I] -= 2 * F.ex[i];
        else C.ex[I] += F.ex[i];
      }
      if (y + 1 < F.h && F.ey[i] != 0) {
        if ((y + 1) / 2 == y / 2) C.diag[I] -= 2 * F.ey[i];
        else C.ey[I] += F.ey[i];
      }
    }
  }
  for (size_t I = 0; I < n; ++I) {
    if (C.diag[I] < 1e-12) C.diag[I] = 0;  // an aggregate without unknowns
  }
  return C;
}

// z = M^{-1} r by one symmetric V-cycle from level l (r in levels[l].b, result in levels[l].x).
void VCycle(std::vector<GridLevel>& levels, size_t l) {
  GridLevel& L = levels[l];
  std::fill(L.x.begin(), L.x.end(), 0.0);
  if (l + 1 == levels.size()) {
    for (int sweep = 0; sweep < 2 * (L.w + L.h); ++sweep) {
      GaussSeidel(L, L.b.data(), L.x.data(), true);
      GaussSeidel(L, L.b.data(), L.x.data(), false);
    }
    return;
  }
  GaussSeidel(L, L.b.data(), L.x.data(), true);
  ApplyLevel(L, L.x.data(), L.r.data());
  GridLevel& C = levels[l + 1];
  std::fill(C.b.begin(), C.b.end(), 0.0);
  for (int y = 0; y < L.h; ++y) {
    for (int x = 0; x < L.w; ++x) {
      const int i = y * L.w + x;
      if (L.diag[i] != 0) C.b[(y / 2) * C.w + x / 2] += L.b[i] - L.r[i];
    }
  }
  VCycle(levels, l + 1);
  for (int y = 0; y < L.h; ++y) {
    for (int x = 0; x < L.w; ++x) {
      const int i = y * L.w + x;
      if (L.diag[i] != 0) L.x[i] += C.x[(y / 2) * C.w + x / 2];
    }
  }
  GaussSeidel(L, L.b.data(), L.x.data(), false);
}

std::vector<GridLevel> BuildHierarchy(GridLevel fine) {
  std::vector<GridLevel> levels;
  levels.push_back(std::move(fine));
  while (levels.back().w > 4 || levels.back().h > 4) levels.push_back(Coarsen(levels.back()));
  for (GridLevel& L : levels) {
    const size_t n = static_cast<size_t>(L.w) * L.h;
    L.x.assign(n, 0);
    L.b.assign(n, 0);
    L.r.assign(n, 0);
  }
  return levels;
}

// Solves A u = b on level 0 (box grid, u holds the initial guess); returns iterations, sets the
// final max |residual|.
int SolvePcg(const PoissonOptions& options, std::vector<GridLevel>& levels, const double* b,
             double* u, double* max_residual) {
  const GridLevel& L = levels[0];
  const size_t n = static_cast<size_t>(L.w) * L.h;
  std::vector<double> r(n), p(n), q(n);
  ApplyLevel(L, u, q.data());
  auto max_abs = [&](const std::vector<double>& v) {
    double m = 0;
    for (size_t i = 0; i < n; ++i) m = std::max(m, std::abs(v[i]));
    return m;
  };
  for (size_t i = 0; i < n; ++i) r[i] = L.diag[i] == 0 ? 0 : b[i] - q[i];
  auto precondition = [&]() {
    std::copy(r.begin(), r.end(), levels[0].b.begin());
    VCycle(levels, 0);
    return levels[0].x.data();
  };
  const double* z = precondition();
  std::copy(z, z + n, p.begin());
  double rz = 0;
  for (size_t i = 0; i < n; ++i) rz += r[i] * z[i];
  int iteration = 0;
  *max_residual = max_abs(r);
  while (*max_residual > options.tolerance && iteration < options.max_iterations) {
    ApplyLevel(L, p.data(), q.data());
    double pq = 0;
    for (size_t i = 0; i < n; ++i) pq += p[i] * q[i];
    if (!(pq > 0)) break;
    const double alpha = rz / pq;
    for (size_t i = 0; i < n; ++i) {
      u[i] += alpha * p[i];
      r[i] -= alpha * q[i];
    }
    ++iteration;
    *max_residual = max_abs(r);
    z = precondition();
    double rz_next = 0;
    for (size_t i = 0; i < n; ++i) rz_next += r[i] * z[i];
    const double beta = rz_next / rz;
    rz = rz_next;
    for (size_t i = 0; i < n; ++i) p[i] = z[i] + beta * p[i];
  }
  return iteration;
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

std::string ToString(PoissonSolver solver) {
  switch (solver) {
    case PoissonSolver::kMultigrid: return "multigrid";
    case PoissonSolver::kDirect: return "direct";
  }
  return "unknown";
}

PoissonSolver PoissonSolverFromString(std::string_view name, const std::string& source) {
  const std::string lower = ToLower(name);
  for (PoissonSolver solver : {PoissonSolver::kMultigrid, PoissonSolver::kDirect}) {
    if (lower == ToString(solver)) return solver;
  }
  throw InputError(source, "",
                   fmt::format("unknown solver '{}'; accepted: multigrid, direct", name));
}

void PoissonOptions::Check() const {
  if (!(tolerance > 0)) VBC_THROW_INPUT("PoissonOptions.tolerance = {}: must be > 0", tolerance);
  if (max_iterations < 1) {
    VBC_THROW_INPUT("PoissonOptions.max_iterations = {}: must be >= 1", max_iterations);
  }
}

Json PoissonOptions::ToJson() const {
  return {{"border", ToString(border)},
          {"solver", ToString(solver)},
          {"tolerance", tolerance},
          {"max_iterations", max_iterations}};
}

Json PoissonSummary::ToJson() const {
  return {{"num_unknowns", num_unknowns},
          {"box", {box.x, box.y, box.width, box.height}},
          {"setup_ms", setup_ms},
          {"solve_ms", solve_ms},
          {"iterations", iterations},
          {"residual", residual},
          {"converged", converged}};
}

PoissonSummary PoissonBlendFloat(const PoissonOptions& options, const cv::Mat& source,
                                 const cv::Mat& destination, const cv::Mat& region_mask,
                                 cv::Mat* result, const cv::Mat& free_boundary) {
  VBC_CHECK(result != nullptr);
  options.Check();
  CheckInputs(source, destination, region_mask);
  if (!free_boundary.empty() && (free_boundary.size() != region_mask.size() || free_boundary.depth() != CV_8U ||
                                 free_boundary.channels() != 1)) {
    throw InputError("poisson blending", "", "the free boundary mask must be CV_8UC1 of the region mask's size");
  }
  Timer timer;
  PoissonSummary summary;
  cv::Mat out;  // the result, CV_32FC3
  destination.convertTo(out, CV_32FC3);  // a new buffer: `result` may alias the destination
  const cv::Mat region = RegionOf(options, region_mask, &summary.box);
  const int width = out.cols, height = out.rows;

  // Number the unknowns of the bounding box, row-major.
  const cv::Rect box = summary.box;
  // The source over the box and the ring around it, CV_32FC3, indexed by image pixel.
  const cv::Rect ring = (box + cv::Size(2, 2) - cv::Point(1, 1)) & cv::Rect(0, 0, width, height);
  cv::Mat g_ring;
  source(ring).convertTo(g_ring, CV_32FC3);
  auto g = [&](int y, int x) -> const cv::Vec3f& {
    return g_ring.at<cv::Vec3f>(y - ring.y, x - ring.x);
  };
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
    const cv::Scalar shift = cv::mean(out) - cv::mean(g_ring);
    cv::add(g_ring, shift, out);
    *result = out;
    summary.setup_ms = timer.ElapsedMs();
    return summary;
  }

  constexpr int kDx[4] = {-1, 1, 0, 0};
  constexpr int kDy[4] = {0, 0, -1, 1};
  // Free boundary pixels are no neighbours, like the image border, in the components of Ω that
  // keep at least one fixed (Dirichlet) neighbour; a component without would be singular, and its
  // free pixels stay fixed.
  cv::Mat components;  // CV_32S over the box, 0 = not in Ω
  std::vector<uint8_t> pinned;
  if (!free_boundary.empty()) {
    const int count = cv::connectedComponents(region(box) != 0, components, 4, CV_32S);
    pinned.assign(count, 0);
    for (int y = box.y; y < box.y + box.height; ++y) {
      for (int x = box.x; x < box.x + box.width; ++x) {
        const int c = components.at<int>(y - box.y, x - box.x);
        if (c == 0 || pinned[c]) continue;
        for (int k = 0; k < 4; ++k) {
          const int qx = x + kDx[k], qy = y + kDy[k];
          if (qx < 0 || qy < 0 || qx >= width || qy >= height || region.at<uchar>(qy, qx)) continue;
          if (!free_boundary.at<uchar>(qy, qx)) pinned[c] = 1;
        }
      }
    }
  }
  auto is_free = [&](int x, int y, int qx, int qy) {
    return !free_boundary.empty() && free_boundary.at<uchar>(qy, qx) &&
           pinned[components.at<int>(y - box.y, x - box.x)];
  };

  // Assemble: row p has |N(p)| on the diagonal, -1 per neighbour in Ω; the right-hand side holds
  // the guidance sum_q (g_p - g_q) plus the Dirichlet values of neighbours outside Ω.
  const bool direct = options.solver == PoissonSolver::kDirect;
  std::vector<Eigen::Triplet<double>> triplets;
  if (direct) triplets.reserve(static_cast<size_t>(n) * 5);
  Eigen::MatrixX3d rhs(n, 3);
  std::vector<int> degree(n);
  for (int y = box.y; y < box.y + box.height; ++y) {
    for (int x = box.x; x < box.x + box.width; ++x) {
      const int p = index[(y - box.y) * box.width + (x - box.x)];
      if (p < 0) continue;
      const cv::Vec3f& gp = g(y, x);
      Eigen::RowVector3d b = Eigen::RowVector3d::Zero();
      for (int k = 0; k < 4; ++k) {
        const int qx = x + kDx[k], qy = y + kDy[k];
        if (qx < 0 || qy < 0 || qx >= width || qy >= height) continue;  // Neumann: no neighbour
        const bool inside_box = box.contains(cv::Point(qx, qy));
        const int q = inside_box ? index[(qy - box.y) * box.width + (qx - box.x)] : -1;
        if (q < 0 && is_free(x, y, qx, qy)) continue;  // a free boundary pixel: no neighbour either
        ++degree[p];
        const cv::Vec3f& gq = g(qy, qx);
        for (int c = 0; c < 3; ++c) b[c] += double(gp[c]) - double(gq[c]);
        if (q >= 0) {
          if (direct) triplets.emplace_back(p, q, -1.0);
        } else {
          const cv::Vec3f& fq = out.at<cv::Vec3f>(qy, qx);
          for (int c = 0; c < 3; ++c) b[c] += fq[c];
        }
      }
      if (direct) triplets.emplace_back(p, p, double(degree[p]));
      rhs.row(p) = b;
    }
  }

  Eigen::MatrixX3d f(n, 3);
  if (direct) {
    Eigen::SparseMatrix<double> A(n, n);
    A.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>>
        solver;
    solver.compute(A);
    // Every component of Ω has a Dirichlet neighbour (Ω is not the whole image), so A is SPD.
    VBC_CHECK(solver.info() == Eigen::Success);
    summary.setup_ms = timer.ElapsedMs();
    timer.Restart();
    f = solver.solve(rhs);
  } else {
    // Level 0 on the box grid, then the hierarchy.
    GridLevel fine;
    fine.w = box.width;
    fine.h = box.height;
    const size_t cells = static_cast<size_t>(box.area());
    fine.diag.assign(cells, 0);
    fine.ex.assign(cells, 0);
    fine.ey.assign(cells, 0);
    for (int by = 0; by < box.height; ++by) {
      for (int bx = 0; bx < box.width; ++bx) {
        const int i = by * box.width + bx;
        if (index[i] < 0) continue;
        fine.diag[i] = degree[index[i]];
        if (bx + 1 < box.width && index[i + 1] >= 0) fine.ex[i] = 1;
        if (by + 1 < box.height && index[i + box.width] >= 0) fine.ey[i] = 1;
      }
    }
    std::vector<GridLevel> levels = BuildHierarchy(std::move(fine));
    summary.setup_ms = timer.ElapsedMs();
    timer.Restart();
    // Per channel: start from the source's values, iterate.
    std::vector<double> b(cells), u(cells);
    for (int c = 0; c < 3; ++c) {
      std::fill(b.begin(), b.end(), 0.0);
      std::fill(u.begin(), u.end(), 0.0);
      for (int by = 0; by < box.height; ++by) {
        for (int bx = 0; bx < box.width; ++bx) {
          const int i = by * box.width + bx;
          if (index[i] < 0) continue;
          b[i] = rhs(index[i], c);
          u[i] = g(box.y + by, box.x + bx)[c];
        }
      }
      double residual = 0;
      const int iterations = SolvePcg(options, levels, b.data(), u.data(), &residual);
      summary.iterations = std::max(summary.iterations, iterations);
      summary.residual = std::max(summary.residual, residual);
      summary.converged = summary.converged && residual <= options.tolerance;
      for (size_t i = 0; i < cells; ++i) {
        if (index[i] >= 0) f(index[i], c) = u[i];
      }
    }
  }

  // Write back.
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
                            cv::Mat* result, const cv::Mat& free_boundary) {
  VBC_CHECK(result != nullptr);
  const int type = destination.type();
  cv::Mat blended;
  const PoissonSummary summary =
      PoissonBlendFloat(options, source, destination, region_mask, &blended, free_boundary);
  blended.convertTo(*result, type);  // rounds and saturates for CV_8UC3
  return summary;
}

}  // namespace vbc
