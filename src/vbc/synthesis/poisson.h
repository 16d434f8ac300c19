// Poisson image blending (Pérez, Gangnet and Blake 2003, "Poisson image editing", seamless cloning
// with the region kept in place); DESIGN.md §5.3: target-silhouette pixels still empty after the
// warps are taken from F_static this way.
//
// Inside the region Ω (nonzero pixels of `region_mask`) the result f solves, per channel and per
// pixel p of Ω, the discrete Poisson equation with the source g as guidance field:
//   sum_{q in N(p)} (f_p - f_q) = sum_{q in N(p)} (g_p - g_q),
// N(p) the 4-neighbours of p that lie inside the image, and f_q = destination_q for q outside Ω
// (Dirichlet values from the destination on the ring around Ω). Outside Ω the result is the
// destination, unchanged.
//
// The image border (PoissonBorder):
//   kNeumann      pixels beyond the image are no neighbours (the natural condition of the
//                 variational problem: across the border the result follows the source's
//                 gradient, nothing is pinned). A region covering the whole image has no Dirichlet
//                 values at all; its result is the source shifted to the destination's mean.
//   kDestination  region pixels on the image's outermost rows and columns keep the destination's
//                 values and act as Dirichlet boundary for the rest.
//
// Solved over the region's bounding box only, in double: by default exactly by sparse Cholesky;
// or with conjugate gradients preconditioned by a multigrid V-cycle (coarse levels by Galerkin
// aggregation of 2x2 cells, symmetric Gauss-Seidel smoothing) to `tolerance`. Each connected
// component of Ω is an independent block of the one system. Colours are in the
// images' own channel order and units (levels 0..255 for CV_8UC3).
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <string_view>

#include "vbc/util/json_io.h"

namespace vbc {

enum class PoissonBorder { kNeumann, kDestination };
// "neumann", "destination".
std::string ToString(PoissonBorder border);
// Inverse of ToString (case-insensitive); InputError lists the accepted names.
PoissonBorder PoissonBorderFromString(std::string_view name,
                                      const std::string& source = "poisson border");

enum class PoissonSolver {
  kMultigrid,  // conjugate gradients preconditioned by an aggregation multigrid V-cycle, to
               // `tolerance`; linear in the box area, but slower than kDirect up to ~50k pixels
  kDirect,     // sparse Cholesky (AMD ordering), exact; the default
};
// "multigrid", "direct".
std::string ToString(PoissonSolver solver);
PoissonSolver PoissonSolverFromString(std::string_view name,
                                      const std::string& source = "poisson solver");

struct PoissonOptions {
  PoissonBorder border = PoissonBorder::kNeumann;  // treatment of the image border, see above
  PoissonSolver solver = PoissonSolver::kDirect;    // see PoissonSolver
  double tolerance = 1e-4;   // multigrid: stop at max |equation residual| below this, levels, > 0
  int max_iterations = 200;  // multigrid: conjugate-gradient iterations per channel, >= 1

  // Throws InputError naming the option, the value and the rule.
  void Check() const;

  Json ToJson() const;
};

struct PoissonSummary {
  int num_unknowns = 0;  // pixels of Ω solved for
  cv::Rect box;          // bounding box of Ω, image pixels (empty when Ω is)
  double setup_ms = 0;   // assembly and factorization
  double solve_ms = 0;   // back-substitution / iterations of the three channels and write-back
  int iterations = 0;    // multigrid: most conjugate-gradient iterations of a channel
  double residual = 0;   // multigrid: largest |equation residual| left, levels
  bool converged = true;  // multigrid: every channel reached `tolerance`

  Json ToJson() const;
};

// Blends `source` into `destination` over `region_mask`. `source` and `destination`: same size,
// same type, CV_8UC3 or CV_32FC3; `region_mask`: CV_8U, same size. `*result` gets CV_32FC3 (not
// rounded). `result` may be the destination. InputError on a size or type mismatch.
// `free_boundary` (optional, CV_8UC1, same size): pixels outside Ω that are no neighbours, as the
// image border under kNeumann: across them the result follows the source's gradient instead of
// being pinned to the destination (a hole beside another surface). In a connected component of Ω
// whose every outside neighbour is free they stay fixed, so that the system keeps a solution.
PoissonSummary PoissonBlendFloat(const PoissonOptions& options, const cv::Mat& source,
                                 const cv::Mat& destination, const cv::Mat& region_mask,
                                 cv::Mat* result, const cv::Mat& free_boundary = cv::Mat());

// As PoissonBlendFloat, the result rounded and clamped to the destination's type (CV_8UC3 or
// CV_32FC3, the latter unclamped).
PoissonSummary PoissonBlend(const PoissonOptions& options, const cv::Mat& source,
                            const cv::Mat& destination, const cv::Mat& region_mask,
                            cv::Mat* result, const cv::Mat& free_boundary = cv::Mat());

}  // namespace vbc
