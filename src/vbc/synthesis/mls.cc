#include "vbc/synthesis/mls.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>

#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace {

// Closer than this (1e-8 px) to a p_i, f returns q_i: the weight is infinite at p_i, and the
// error of snapping is |Df| * 1e-8 px.
constexpr double kSnapSquaredDistance = 1e-16;
// Coordinates beyond this (in px) could overflow |p - v|^(2 alpha); no image is that large.
constexpr double kMaxCoordinate = 1e8;
// Relative thresholds under which a fitted map is rounding noise rather than data: the weighted
// covariance of the p_i for affine (det / trace^2, i.e. about lambda_min / lambda_max), the
// weighted spread of the p_i for similarity, the rotation term for rigid.
constexpr double kAffineDegenerate = 1e-10;
constexpr double kSimilarityDegenerate = 1e-12;
constexpr double kRigidDegenerate = 1e-10;

struct KindName {
  MlsKind kind;
  const char* name;
};
constexpr KindName kKindNames[] = {
    {MlsKind::kAffine, "affine"}, {MlsKind::kSimilarity, "similarity"}, {MlsKind::kRigid, "rigid"}};

// Grid nodes along one image axis of `n` pixels: multiples of `step`, plus the last pixel, so
// the last cell may be narrower. Pixel x lies in cell min(x / step, cells - 1).
struct GridAxis {
  GridAxis(int n, int step) : n(n), step(step), cells(std::max(1, (n - 1 + step - 1) / step)) {}
  int Node(int i) const { return std::min(i * step, n - 1); }
  int nodes() const { return cells + 1; }
  int n, step, cells;
};

void CheckMask(const cv::Mat& mask, cv::Size size, const char* name) {
  if (mask.empty()) return;
  if (mask.type() != CV_8UC1 || mask.size() != size) {
    VBC_THROW_INPUT("MlsBackwardMap: the {} mask is type {} of {}x{}, expected CV_8UC1 of {}x{} "
                    "(or empty)",
                    name, mask.type(), mask.cols, mask.rows, size.width, size.height);
  }
}

void CheckMapSize(cv::Size size) {
  if (size.width <= 0 || size.height <= 0) {
    VBC_THROW_INPUT("MlsBackwardMap: the target size is {}x{}, expected a positive width and height",
                    size.width, size.height);
  }
}

// Writes the pixels of one grid cell: bilinear between its exact corners where that is accurate,
// split in four (down to single pixels, whose corners are exact) where it is not. A cell is
// [x0, x1] x [y0, y1] between corners and owns pixels [x0, x_end) x [y0, y_end) (x_end = x1,
// except x1 + 1 at the image's last column; same for y).
class CellFiller {
 public:
  CellFiller(const MlsDeformer& deformer, const cv::Mat& domain, const cv::Mat& exact,
             const std::vector<int>& constraints_in_cell, cv::Mat* map)
      : deformer_(deformer),
        domain_(domain),
        exact_(exact),
        constraints_(constraints_in_cell),
        map_(map),
        refine_(std::isfinite(deformer.options().max_interpolation_error)),
        tolerance_(static_cast<float>(refine_ ? deformer.options().max_interpolation_error : 0)) {}

  struct Counts {
    int64_t domain_pixels = 0, exact_pixels = 0, refinement_evaluations = 0;
  };

  // corners: f at (x0, y0), (x1, y0), (x0, y1), (x1, y1).
  void Fill(int x0, int x1, int x_end, int y0, int y1, int y_end, const std::array<Vec2f, 4>& f,
            Counts* counts) {
    const bool splittable = refine_ && (x1 - x0 > 1 || y1 - y0 > 1);
    if (splittable && NeedsSplit(x0, x1, x_end, y0, y1, y_end, f, counts)) {
      Split(x0, x1, x_end, y0, y1, y_end, f, counts);
      return;
    }
    WriteBilinear(x0, x1, x_end, y0, y1, y_end, f, counts);
  }

 private:
  static Vec2f Bilinear(const std::array<Vec2f, 4>& f, float tx, float ty) {
    const Vec2f top = f[0] + tx * (f[1] - f[0]);
    const Vec2f bottom = f[2] + tx * (f[3] - f[2]);
    return top + ty * (bottom - top);
  }
  static float T(double x, int x0, int x1) {
    return x1 > x0 ? static_cast<float>((x - x0) / (x1 - x0)) : 0.f;
  }
  Vec2f Eval(int x, int y, Counts* counts) {
    ++counts->refinement_evaluations;
    return deformer_.Map(Vec2d(x, y)).cast<float>();
  }

  // True when some pixel here will be interpolated and either the cell centre or a constraint
  // inside the cell (whose f is q_i) misses the bilinear estimate by more than the tolerance.
  bool NeedsSplit(int x0, int x1, int x_end, int y0, int y1, int y_end,
                  const std::array<Vec2f, 4>& f, Counts* counts) {
    bool interpolated = false;
    for (int y = y0; y < y_end && !interpolated; ++y) {
      const uint8_t* in = domain_.empty() ? nullptr : domain_.ptr<uint8_t>(y);
      const uint8_t* ex = exact_.empty() ? nullptr : exact_.ptr<uint8_t>(y);
      for (int x = x0; x < x_end && !interpolated; ++x) {
        interpolated = (!in || in[x]) && (!ex || !ex[x]);
      }
    }
    if (!interpolated) return false;
    for (int i : constraints_) {
      const Vec2d p = deformer_.p(i);
      if (p.x() < x0 || p.x() > x1 || p.y() < y0 || p.y() > y1) continue;
      const Vec2f estimate = Bilinear(f, T(p.x(), x0, x1), T(p.y(), y0, y1));
      if ((estimate - deformer_.q(i).cast<float>()).norm() > tolerance_) return true;
    }
    const int xm = (x0 + x1) / 2, ym = (y0 + y1) / 2;
    const Vec2f centre = Eval(xm, ym, counts);
    return (Bilinear(f, T(xm, x0, x1), T(ym, y0, y1)) - centre).norm() > tolerance_;
  }

  void Split(int x0, int x1, int x_end, int y0, int y1, int y_end, const std::array<Vec2f, 4>& f,
             Counts* counts) {
    // Up to 3 x 3 corners; an axis of length <= 1 is not split.
    const int xs[3] = {x0, (x0 + x1) / 2, x1}, ys[3] = {y0, (y0 + y1) / 2, y1};
    const bool split_x = x1 - x0 > 1, split_y = y1 - y0 > 1;
    Vec2f g[3][3];
    g[0][0] = f[0], g[0][2] = f[1], g[2][0] = f[2], g[2][2] = f[3];
    if (split_x) g[0][1] = Eval(xs[1], y0, counts), g[2][1] = Eval(xs[1], y1, counts);
    if (split_y) g[1][0] = Eval(x0, ys[1], counts), g[1][2] = Eval(x1, ys[1], counts);
    if (split_x && split_y) g[1][1] = Eval(xs[1], ys[1], counts);
    const int ix[3] = {0, split_x ? 1 : 2, 2}, iy[3] = {0, split_y ? 1 : 2, 2};
    for (int a = 0; a < (split_y ? 2 : 1); ++a) {
      const int r0 = a == 0 ? 0 : 1, r1 = split_y && a == 0 ? 1 : 2;
      const int sy0 = ys[iy[r0]], sy1 = ys[iy[r1]], sy_end = r1 == 2 ? y_end : sy1;
      for (int b = 0; b < (split_x ? 2 : 1); ++b) {
        const int c0 = b == 0 ? 0 : 1, c1 = split_x && b == 0 ? 1 : 2;
        const int sx0 = xs[ix[c0]], sx1 = xs[ix[c1]], sx_end = c1 == 2 ? x_end : sx1;
        Fill(sx0, sx1, sx_end, sy0, sy1, sy_end,
             {g[iy[r0]][ix[c0]], g[iy[r0]][ix[c1]], g[iy[r1]][ix[c0]], g[iy[r1]][ix[c1]]}, counts);
      }
    }
  }

  void WriteBilinear(int x0, int x1, int x_end, int y0, int y1, int y_end,
                     const std::array<Vec2f, 4>& f, Counts* counts) {
    const cv::Vec2f outside(-1.f, -1.f);
    const float inv_w = x1 > x0 ? 1.f / (x1 - x0) : 0.f;
    for (int y = y0; y < y_end; ++y) {
      const uint8_t* in = domain_.empty() ? nullptr : domain_.ptr<uint8_t>(y);
      const uint8_t* ex = exact_.empty() ? nullptr : exact_.ptr<uint8_t>(y);
      cv::Vec2f* out = map_->ptr<cv::Vec2f>(y);
      const float ty = T(y, y0, y1);
      const Vec2f left = f[0] + ty * (f[2] - f[0]);
      const Vec2f delta = f[1] + ty * (f[3] - f[1]) - left;
      for (int x = x0; x < x_end; ++x) {
        if (in && !in[x]) {
          out[x] = outside;
        } else if (ex && ex[x]) {
          const Vec2d s = deformer_.Map(Vec2d(x, y));
          out[x] = cv::Vec2f(static_cast<float>(s.x()), static_cast<float>(s.y()));
          ++counts->domain_pixels;
          ++counts->exact_pixels;
        } else {
          const float t = (x - x0) * inv_w;
          out[x] = cv::Vec2f(left.x() + t * delta.x(), left.y() + t * delta.y());
          ++counts->domain_pixels;
        }
      }
    }
  }

  const MlsDeformer& deformer_;
  const cv::Mat& domain_;
  const cv::Mat& exact_;
  const std::vector<int>& constraints_;
  cv::Mat* map_;
  bool refine_;  // false when max_interpolation_error is infinite
  float tolerance_;
};

}  // namespace

std::string ToString(MlsKind kind) {
  for (const KindName& k : kKindNames) {
    if (k.kind == kind) return k.name;
  }
  VBC_CHECK(false);
  return {};
}

MlsKind MlsKindFromString(const std::string& name) {
  const std::string lower = ToLower(Trim(name));
  std::vector<std::string> names;
  for (const KindName& k : kKindNames) {
    if (lower == k.name) return k.kind;
    names.push_back(k.name);
  }
  VBC_THROW_INPUT("unknown MLS kind '{}'; expected one of: {}", name, JoinNames(names));
}

void MlsOptions::Check() const {
  if (!(alpha > 0 && alpha <= 8)) {
    VBC_THROW_INPUT("MlsOptions.alpha = {}: must be in (0, 8]", alpha);
  }
  if (!(max_interpolation_error > 0)) {
    VBC_THROW_INPUT("MlsOptions.max_interpolation_error = {}: must be > 0 pixels (infinity turns "
                    "refinement off)",
                    max_interpolation_error);
  }
  if (grid_step < 1 || grid_step > 256) {
    VBC_THROW_INPUT("MlsOptions.grid_step = {}: must be in [1, 256] pixels", grid_step);
  }
  bool known = false;
  for (const KindName& k : kKindNames) known |= k.kind == kind;
  if (!known) VBC_THROW_INPUT("MlsOptions.kind = {}: not an MlsKind", static_cast<int>(kind));
}

MlsDeformer::MlsDeformer(const MlsOptions& options, std::vector<Vec2d> p, std::vector<Vec2d> q)
    : options_(options), kind_(options.kind) {
  options_.Check();
  if (p.size() != q.size()) {
    VBC_THROW_INPUT("MlsDeformer: {} target points p but {} source points q; expected one q per p",
                    p.size(), q.size());
  }
  if (p.empty()) VBC_THROW_INPUT("MlsDeformer: no constraints; expected at least one (p, q) pair");
  for (size_t i = 0; i < p.size(); ++i) {
    for (const auto& [which, v] : {std::pair{"p", p[i]}, std::pair{"q", q[i]}}) {
      if (!v.allFinite() || v.cwiseAbs().maxCoeff() > kMaxCoordinate) {
        VBC_THROW_INPUT("MlsDeformer: constraint {}: {} = ({}, {}) is not a finite pixel position "
                        "(|x|, |y| <= {})",
                        i, which, v.x(), v.y(), kMaxCoordinate);
      }
    }
  }

  falloff_ = options_.alpha == 1.0   ? Falloff::kInverseSquare
             : options_.alpha == 2.0 ? Falloff::kInverseFourth
                                     : Falloff::kPow;

  // Affine needs the p_i to span the plane: with fewer than 3, or collinear ones, every weighted
  // covariance is singular. Decide once from the unweighted covariance (det / trace^2 is about
  // lambda_min / lambda_max); MapImpl still guards each point against near-singular weights.
  if (kind_ == MlsKind::kAffine) {
    Vec2d mean = Vec2d::Zero();
    for (const Vec2d& pi : p) mean += pi;
    mean /= static_cast<double>(p.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const Vec2d& pi : p) cov += (pi - mean) * (pi - mean).transpose();
    const double trace = cov.trace();
    if (p.size() < 3 || !(cov.determinant() > kAffineDegenerate * trace * trace)) {
      kind_ = MlsKind::kSimilarity;
    }
  }

  const size_t n = p.size();
  px_.resize(n);
  py_.resize(n);
  qx_.resize(n);
  qy_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    px_[i] = p[i].x();
    py_[i] = p[i].y();
    qx_[i] = q[i].x();
    qy_[i] = q[i].y();
  }
}

// One pass over the constraints accumulates every weighted sum relative to v: d_i = p_i - v,
// e_i = q_i - v. Centred sums follow from raw ones, e.g. sum w p^ p^T = sum w d d^T - W d* d*^T
// with W = sum w and d* = p* - v, so no second pass is needed; working relative to v keeps the
// subtraction well conditioned (the nearest p_i dominates and its d_i is small).
template <MlsKind kKind, MlsDeformer::Falloff kFalloff>
Vec2d MlsDeformer::MapImpl(double vx, double vy) const {
  const int n = size();
  const double* px = px_.data();
  const double* py = py_.data();
  const double* qx = qx_.data();
  const double* qy = qy_.data();
  const double alpha = options_.alpha;

  // At a constraint the weight is infinite: f is its q (the first one there).
  bool snap = false;
#pragma omp simd reduction(|| : snap)
  for (int i = 0; i < n; ++i) {
    const double dx = px[i] - vx, dy = py[i] - vy;
    snap = snap || dx * dx + dy * dy < kSnapSquaredDistance;
  }
  if (snap) [[unlikely]] {
    for (int i = 0; i < n; ++i) {
      const double dx = px[i] - vx, dy = py[i] - vy;
      if (dx * dx + dy * dy < kSnapSquaredDistance) return Vec2d(qx[i], qy[i]);
    }
  }

  double sw = 0, swdx = 0, swdy = 0, swex = 0, swey = 0;
  // Affine: sum w d d^T (sxx, sxy, syy) and sum w d e^T (mxx, mxy, myx, myy).
  // Similarity / rigid: sum w |d|^2 (sxx), sum w |e|^2 (syy), sum w conj(d) e (mxx + i mxy).
  double sxx = 0, sxy = 0, syy = 0, mxx = 0, mxy = 0, myx = 0, myy = 0;
  // Vectorized (OpenMP simd, two doubles per SSE2 instruction): the sums' order differs from a
  // plain loop's by rounding only.
#pragma omp simd reduction(+ : sw, swdx, swdy, swex, swey, sxx, sxy, syy, mxx, mxy, myx, myy)
  for (int i = 0; i < n; ++i) {
    const double dx = px[i] - vx, dy = py[i] - vy;
    const double ex = qx[i] - vx, ey = qy[i] - vy;
    const double d2 = dx * dx + dy * dy;
    double w;
    if constexpr (kFalloff == Falloff::kInverseSquare) {
      w = 1.0 / d2;
    } else if constexpr (kFalloff == Falloff::kInverseFourth) {
      w = 1.0 / (d2 * d2);
    } else {
      w = std::pow(d2, -alpha);
    }
    const double wdx = w * dx, wdy = w * dy;
    sw += w;
    swdx += wdx;
    swdy += wdy;
    swex += w * ex;
    swey += w * ey;
    if constexpr (kKind == MlsKind::kAffine) {
      sxx += wdx * dx;
      sxy += wdx * dy;
      syy += wdy * dy;
      mxx += wdx * ex;
      mxy += wdx * ey;
      myx += wdy * ex;
      myy += wdy * ey;
    } else {
      sxx += w * d2;
      if constexpr (kKind == MlsKind::kRigid) syy += w * (ex * ex + ey * ey);
      mxx += wdx * ex + wdy * ey;
      mxy += wdx * ey - wdy * ex;
    }
  }

  // Weighted centroids relative to v: c = p* - v, g = q* - v. Then v - p* = -c, q* = v + g.
  const double inv_sw = 1.0 / sw;
  const double cx = swdx * inv_sw, cy = swdy * inv_sw;
  const double gx = swex * inv_sw, gy = swey * inv_sw;

  // Centred sums: mu = sum w |p^|^2, (re, im) = sum w conj(p^) q^ (the similarity numerator);
  // spread = sum w |d|^2, the scale of mu's rounding error.
  double mu, re, im, spread;
  if constexpr (kKind == MlsKind::kAffine) {
    // Paper eq. 5: f(v) = q* + Q^T P^-1 (v - p*), P = sum w p^ p^T, Q = sum w p^ q^T.
    const double pxx = sxx - sw * cx * cx, pxy = sxy - sw * cx * cy, pyy = syy - sw * cy * cy;
    const double qxx = mxx - sw * cx * gx, qxy = mxy - sw * cx * gy;
    const double qyx = myx - sw * cy * gx, qyy = myy - sw * cy * gy;
    const double det = pxx * pyy - pxy * pxy, trace = pxx + pyy;
    if (det > kAffineDegenerate * trace * trace) [[likely]] {
      // u = P^-1 (v - p*) = -P^-1 c.
      const double ux = -(pyy * cx - pxy * cy) / det;
      const double uy = -(pxx * cy - pxy * cx) / det;
      return Vec2d(vx + gx + qxx * ux + qyx * uy, vy + gy + qxy * ux + qyy * uy);
    }
    // Near-singular weighted covariance (the weights concentrate on collinear p_i): the
    // similarity fit from the same sums.
    mu = trace;
    re = qxx + qyy;
    im = qxy - qyx;
    spread = sxx + syy;
  } else {
    mu = sxx - sw * (cx * cx + cy * cy);
    re = mxx - sw * (cx * gx + cy * gy);
    im = mxy - sw * (cx * gy - cy * gx);
    spread = sxx;
  }

  // f(v) = q* + z (v - p*) with the complex factor z = a + ib: the similarity (paper eq. 6,
  // z = sum w conj(p^) q^ / mu) or its rotation part for rigid (eq. 8, z / |z|). Where the p_i
  // have no spread (one pair, or all at one point) the factor is noise: translate only.
  double a = 1, b = 0;
  if constexpr (kKind == MlsKind::kRigid) {
    const double r2 = re * re + im * im;
    // |sum w conj(p^) q^| <= sqrt(sum w |d|^2 sum w |e|^2), the scale of its rounding error.
    if (r2 > kRigidDegenerate * kRigidDegenerate * sxx * syy) {
      const double inv_r = 1.0 / std::sqrt(r2);
      a = re * inv_r;
      b = im * inv_r;
    }
  } else {
    if (mu > kSimilarityDegenerate * spread) {
      a = re / mu;
      b = im / mu;
    }
  }
  return Vec2d(vx + gx - (a * cx - b * cy), vy + gy - (a * cy + b * cx));
}

Vec2d MlsDeformer::Map(const Vec2d& v) const {
  const double x = v.x(), y = v.y();
  auto dispatch = [&]<MlsKind kKind>() -> Vec2d {
    switch (falloff_) {
      case Falloff::kInverseSquare:
        return MapImpl<kKind, Falloff::kInverseSquare>(x, y);
      case Falloff::kInverseFourth:
        return MapImpl<kKind, Falloff::kInverseFourth>(x, y);
      case Falloff::kPow:
        return MapImpl<kKind, Falloff::kPow>(x, y);
    }
    return MapImpl<kKind, Falloff::kPow>(x, y);
  };
  switch (kind_) {
    case MlsKind::kAffine:
      return dispatch.template operator()<MlsKind::kAffine>();
    case MlsKind::kSimilarity:
      return dispatch.template operator()<MlsKind::kSimilarity>();
    case MlsKind::kRigid:
      return dispatch.template operator()<MlsKind::kRigid>();
  }
  return dispatch.template operator()<MlsKind::kRigid>();
}

void MlsBackwardMap(const MlsDeformer& deformer, cv::Size size, const cv::Mat& domain,
                    const cv::Mat& exact, cv::Mat* map, MlsMapStats* stats) {
  VBC_CHECK(map != nullptr);
  CheckMapSize(size);
  CheckMask(domain, size, "domain");
  CheckMask(exact, size, "exact");
  map->create(size, CV_32FC2);

  const int step = deformer.options().grid_step;
  const GridAxis ax(size.width, step), ay(size.height, step);
  const int nodes_x = ax.nodes();

  // Per-column cell index and bilinear weight, shared by every row.
  std::vector<int> cell_of_x(size.width);
  std::vector<float> tx(size.width);
  for (int x = 0; x < size.width; ++x) {
    const int c = std::min(x / step, ax.cells - 1);
    cell_of_x[x] = c;
    tx[x] = static_cast<float>(x - ax.Node(c)) / std::max(1, ax.Node(c + 1) - ax.Node(c));
  }

  // 1. Cells holding at least one domain pixel. Masks are mostly empty, so test 8 bytes at a time
  // and look at single bytes only for nonzero words that straddle two cells.
  std::vector<uint8_t> touched(static_cast<size_t>(ax.cells) * ay.cells, domain.empty() ? 1 : 0);
  if (!domain.empty()) {
    ParallelForRange(ay.cells, 1, [&](int64_t begin, int64_t end) {
      for (int64_t cy = begin; cy < end; ++cy) {
        uint8_t* flags = &touched[cy * ax.cells];
        const int y_end = cy + 1 == ay.cells ? size.height : ay.Node(static_cast<int>(cy) + 1);
        for (int y = ay.Node(static_cast<int>(cy)); y < y_end; ++y) {
          const uint8_t* row = domain.ptr<uint8_t>(y);
          int x = 0;
          for (; x + 8 <= size.width; x += 8) {
            uint64_t word;
            std::memcpy(&word, row + x, sizeof(word));
            if (word == 0) continue;
            if (cell_of_x[x] == cell_of_x[x + 7]) {
              flags[cell_of_x[x]] = 1;
            } else {
              for (int k = x; k < x + 8; ++k) flags[cell_of_x[k]] |= row[k] != 0;
            }
          }
          for (; x < size.width; ++x) flags[cell_of_x[x]] |= row[x] != 0;
        }
      }
    });
  }

  // 2. Exact f at every corner of a touched cell (also where the corner is outside the domain).
  std::vector<Vec2f> node_value(static_cast<size_t>(nodes_x) * ay.nodes(), Vec2f::Zero());
  std::atomic<int64_t> grid_nodes{0};
  ParallelForRange(ay.nodes(), 1, [&](int64_t begin, int64_t end) {
    int64_t count = 0;
    for (int64_t ny = begin; ny < end; ++ny) {
      for (int nx = 0; nx < nodes_x; ++nx) {
        bool needed = false;
        for (int64_t cy = std::max<int64_t>(ny - 1, 0); cy <= std::min<int64_t>(ny, ay.cells - 1);
             ++cy) {
          for (int cx = std::max(nx - 1, 0); cx <= std::min(nx, ax.cells - 1); ++cx) {
            needed |= touched[cy * ax.cells + cx] != 0;
          }
        }
        if (!needed) continue;
        node_value[ny * nodes_x + nx] =
            deformer.Map(Vec2d(ax.Node(nx), ay.Node(static_cast<int>(ny)))).cast<float>();
        ++count;
      }
    }
    grid_nodes += count;
  });

  // 3. Pixels, one cell row per task: cells without domain pixels get (-1, -1); the others are
  // interpolated (and refined where needed) by CellFiller.
  std::vector<std::vector<int>> constraints_of_cell(static_cast<size_t>(ax.cells) * ay.cells);
  for (int i = 0; i < deformer.size(); ++i) {
    const Vec2d p = deformer.p(i);
    if (p.x() < 0 || p.y() < 0 || p.x() > size.width - 1 || p.y() > size.height - 1) continue;
    const int cx = std::min(static_cast<int>(p.x()) / step, ax.cells - 1);
    const int cy = std::min(static_cast<int>(p.y()) / step, ay.cells - 1);
    constraints_of_cell[cy * ax.cells + cx].push_back(i);
  }
  std::atomic<int64_t> domain_pixels{0}, exact_pixels{0}, refinement_evaluations{0};
  ParallelForRange(ay.cells, 1, [&](int64_t begin, int64_t end) {
    CellFiller::Counts counts;
    const cv::Vec2f outside(-1.f, -1.f);
    for (int64_t cy = begin; cy < end; ++cy) {
      const int y0 = ay.Node(static_cast<int>(cy)), y1 = ay.Node(static_cast<int>(cy) + 1);
      const int y_end = cy + 1 == ay.cells ? size.height : y1;
      const Vec2f* top = &node_value[cy * nodes_x];
      const Vec2f* bottom = top + nodes_x;
      for (int c = 0; c < ax.cells; ++c) {
        const int x0 = ax.Node(c), x1 = ax.Node(c + 1);
        const int x_end = c + 1 == ax.cells ? size.width : x1;
        if (!touched[cy * ax.cells + c]) {
          for (int y = y0; y < y_end; ++y) {
            cv::Vec2f* out = map->ptr<cv::Vec2f>(y);
            std::fill(out + x0, out + x_end, outside);
          }
          continue;
        }
        CellFiller filler(deformer, domain, exact, constraints_of_cell[cy * ax.cells + c], map);
        filler.Fill(x0, x1, x_end, y0, y1, y_end, {top[c], top[c + 1], bottom[c], bottom[c + 1]},
                    &counts);
      }
    }
    domain_pixels += counts.domain_pixels;
    exact_pixels += counts.exact_pixels;
    refinement_evaluations += counts.refinement_evaluations;
  });

  if (stats) {
    stats->domain_pixels = domain_pixels;
    stats->exact_pixels = exact_pixels;
    stats->interpolated_pixels = domain_pixels - exact_pixels;
    stats->grid_nodes = grid_nodes;
    stats->refinement_evaluations = refinement_evaluations;
  }
}

void MlsBackwardMapReference(const MlsDeformer& deformer, cv::Size size, const cv::Mat& domain,
                             cv::Mat* map) {
  VBC_CHECK(map != nullptr);
  CheckMapSize(size);
  CheckMask(domain, size, "domain");
  map->create(size, CV_32FC2);
  for (int y = 0; y < size.height; ++y) {
    cv::Vec2f* out = map->ptr<cv::Vec2f>(y);
    for (int x = 0; x < size.width; ++x) {
      if (!domain.empty() && !domain.at<uint8_t>(y, x)) {
        out[x] = cv::Vec2f(-1.f, -1.f);
        continue;
      }
      const Vec2d s = deformer.Map(Vec2d(x, y));
      out[x] = cv::Vec2f(static_cast<float>(s.x()), static_cast<float>(s.y()));
    }
  }
}

}  // namespace vbc
