// Moving-least-squares image deformation: Schaefer, McPhail, Warren, "Image deformation using
// moving least squares", SIGGRAPH 2006. The warping core of synthesis (DESIGN.md §5; paper §6 of
// Xu et al. 2011): a body part of a database frame is warped into the target frame by the MLS
// deformation that carries the part's projected skeleton/mesh constraints onto the query's.
//
// Conventions:
//  - Pixel coordinates as everywhere in vbc: (x, y), x right, y down, (0, 0) is the centre of the
//    top-left pixel; the same convention as cv::remap, so a map from MlsBackwardMap can be passed
//    to cv::remap directly.
//  - The deformation is a BACKWARD map: constraints p_i are positions in the TARGET image, q_i the
//    positions in the SOURCE image they must come from. f(v) is the source point to sample for the
//    target point v, and f(p_i) = q_i. Backward mapping leaves no holes in the target.
//
// For a point v the paper fits, with weights w_i = 1 / |p_i - v|^(2 alpha), the best map l_v of the
// chosen class (affine, similarity, rigid) taking the weighted centroid p* to q* and the p_i to the
// q_i, and returns l_v(v). All three have O(n) closed forms (paper §2.1-2.3); in complex notation
// (z = x + iy) with p^_i = p_i - p*, q^_i = q_i - q*:
//  - similarity: f(v) = q* + c (v - p*),  c = sum w_i conj(p^_i) q^_i / sum w_i |p^_i|^2;
//  - rigid:      f(v) = q* + c/|c| (v - p*)  (the paper's |v - p*| f_r / |f_r|, eq. 8);
//  - affine:     f(v) = q* + (sum w p^ q^T)^T (sum w p^ p^T)^-1 (v - p*)  (eq. 5).
// Every sum is accumulated relative to v in one pass over the constraints, without allocation.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "vbc/geometry/types.h"

namespace vbc {

// The class of local map fitted at each point (paper §2.1-2.3).
enum class MlsKind {
  kAffine,      // non-uniform scaling and shear; needs >= 3 non-collinear constraints.
  kSimilarity,  // rotation + uniform scale.
  kRigid,       // rotation only: keeps local shape, the paper's choice for characters.
};

std::string ToString(MlsKind kind);  // "affine", "similarity", "rigid"
// Case-insensitive; throws InputError listing the accepted names otherwise.
MlsKind MlsKindFromString(const std::string& name);

struct MlsOptions {
  MlsKind kind = MlsKind::kRigid;  // paper §2.3: rigid looks the most natural.
  // Weight falloff w_i = 1 / |p_i - v|^(2 alpha), in (0, 8]; paper §2 uses alpha = 1. Larger
  // values make the deformation more local. alpha = 1 and 2 take a fast path (no pow()).
  double alpha = 1.0;
  // MlsBackwardMap: spacing of the coarse grid where f is evaluated exactly, in pixels, in
  // [1, 256]; 1 evaluates every pixel. The paper (§2) also evaluates on a grid and interpolates.
  int grid_step = 8;
  // MlsBackwardMap: a grid cell whose centre (or a constraint inside it) misses the bilinear
  // estimate by more than this, in pixels (> 0), is split in four, recursively, down to single
  // pixels. Near the constraints f bends sharply (the weights are singular there) and plain
  // bilinear on an 8 px grid errs by up to ~1.4 px under 15% strain; this default keeps it near
  // 0.3 px for ~2.5x the evaluations. Infinity turns refinement off (plain bilinear).
  double max_interpolation_error = 0.25;

  // Throws InputError naming the field, its value and the rule it breaks.
  void Check() const;
};

// The MLS deformation for one constraint set; immutable and safe to share between threads.
class MlsDeformer {
 public:
  // p: constraint positions in the target image; q: where each must come from in the source.
  // Throws InputError when the options are invalid, the sizes differ, there is no pair, or a
  // coordinate is not finite. Affine needs 3 non-collinear p_i; when they are fewer or collinear
  // the deformer falls back to similarity (effective_kind() says which one runs). A single pair is
  // a pure translation for every kind. Where several p_i coincide, f at that point is the q of the
  // first; elsewhere all of them count.
  MlsDeformer(const MlsOptions& options, std::vector<Vec2d> p, std::vector<Vec2d> q);

  // f(v): the source point for target point v, by the paper's closed form (exact, O(n)). For v
  // within 1e-8 px of a p_i returns q_i (the weight is infinite there).
  Vec2d Map(const Vec2d& v) const;

  int size() const { return static_cast<int>(px_.size()); }
  const MlsOptions& options() const { return options_; }
  MlsKind effective_kind() const { return kind_; }
  Vec2d p(int i) const { return Vec2d(px_[i], py_[i]); }
  Vec2d q(int i) const { return Vec2d(qx_[i], qy_[i]); }

 private:
  enum class Falloff { kInverseSquare, kInverseFourth, kPow };  // alpha = 1, alpha = 2, other

  template <MlsKind kKind, Falloff kFalloff>
  Vec2d MapImpl(double vx, double vy) const;

  MlsOptions options_;
  MlsKind kind_;  // options_.kind, or kSimilarity when affine is degenerate
  Falloff falloff_;
  // Structure of arrays: the per-point loop reads four contiguous streams.
  std::vector<double> px_, py_, qx_, qy_;
};

// What MlsBackwardMap did.
struct MlsMapStats {
  int64_t domain_pixels = 0;        // pixels written with a source position
  int64_t exact_pixels = 0;         // of those, evaluated with Map() (the `exact` mask)
  int64_t interpolated_pixels = 0;  // of those, bilinear in a grid cell
  int64_t grid_nodes = 0;           // grid nodes evaluated with Map()
  int64_t refinement_evaluations = 0;  // Map() calls testing and splitting cells
};

// Dense backward map of `size`: *map becomes CV_32FC2 holding, for each pixel of `domain`, the
// source (x, y) to sample (f of the pixel centre); pixels outside the domain get (-1, -1), which
// cv::remap treats as outside the source.
//  - domain: CV_8UC1 of `size`, nonzero = compute; empty = every pixel.
//  - exact:  CV_8UC1 of `size`, nonzero = evaluate this pixel with Map() (e.g. near body-part
//    boundaries, where two warps are blended); empty = none. These pixels equal
//    MlsBackwardMapReference bit for bit.
// Every other domain pixel is interpolated bilinearly between the 4 corners of its grid cell
// (nodes at multiples of grid_step, plus the last row/column of the image), whose values are
// exact. Corners are evaluated for every cell that holds a domain pixel, also where a corner itself
// lies outside the domain: f is a smooth map of the whole plane, so the domain outline needs no
// exact evaluation, only `exact` does. Cells where bilinear is not accurate enough (the test of
// MlsOptions::max_interpolation_error, at the cell centre and at constraints inside the cell) are
// split in four recursively; the test samples one point per cell, so it bounds the error in
// practice, not in theory.
// Parallel over cell rows. Throws InputError when the masks have the wrong type or size.
void MlsBackwardMap(const MlsDeformer& deformer, cv::Size size, const cv::Mat& domain,
                    const cv::Mat& exact, cv::Mat* map, MlsMapStats* stats = nullptr);

// Plain reference: Map() at every domain pixel, one thread. Same output format as MlsBackwardMap.
void MlsBackwardMapReference(const MlsDeformer& deformer, cv::Size size, const cv::Mat& domain,
                             cv::Mat* map);

}  // namespace vbc
