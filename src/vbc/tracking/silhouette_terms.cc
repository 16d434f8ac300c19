// SilhouetteTerm and ContourTerm (energy_terms.h).
#include <cmath>

#include "vbc/tracking/energy_terms.h"
#include "vbc/tracking/projection.h"
#include "vbc/util/parallel.h"

namespace vbc {
namespace {

using RowJacobian = Eigen::Map<Eigen::Matrix<double, 1, Eigen::Dynamic>>;
using PointJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;

int CountUsed(const std::vector<const MaskField*>& fields) {
  int n = 0;
  for (const MaskField* f : fields) n += f != nullptr;
  return n;
}

}  // namespace

SilhouetteTerm::SilhouetteTerm(const TermContext& context, std::vector<const MaskField*> fields,
                               std::vector<int> vertices, double weight, double huber_px)
    : ModelTerm(context, static_cast<int>(vertices.size()) * CountUsed(fields), "silhouette"),
      fields_(std::move(fields)),
      vertices_(std::move(vertices)),
      num_cameras_used_(CountUsed(fields_)),
      huber_px_(huber_px) {
  scale_ = std::sqrt(weight / std::max(1, num_residuals()));
}

bool SilhouetteTerm::Evaluate(double const* const* parameters, double* residuals,
                              double** jacobians) const {
  const ArticulatedModel& model = *context_.model;
  const int np = model.num_parameters();
  const ModelState state = PoseModel(parameters);
  double* jac_out = JacobianOut(jacobians);
  // Vertices in parallel: each writes its own residual rows.
  ParallelForRange(static_cast<int64_t>(vertices_.size()), 64, [&](int64_t begin, int64_t end) {
    PointJacobian dp(3, np);
    for (int64_t i = begin; i < end; ++i) {
      const Vec3d p = model.Vertex(state, vertices_[i], jac_out ? dp.data() : nullptr);
      int row = static_cast<int>(i) * num_cameras_used_;
      for (size_t c = 0; c < fields_.size(); ++c) {
        if (fields_[c] == nullptr) continue;
        Vec2d pixel;
        Eigen::Matrix<double, 2, 3> dpix;
        double value = 0, slope = 0;
        Vec2d gradient = Vec2d::Zero();
        if (ProjectWithJacobian((*context_.cameras)[c], p, &pixel, &dpix)) {
          value = HuberResidual(SampleField(fields_[c]->outside, pixel, &gradient), huber_px_, &slope);
        }
        residuals[row] = scale_ * value;
        if (jac_out != nullptr) {
          RowJacobian j(jac_out + static_cast<int64_t>(row) * np, np);
          if (slope == 0) {
            j.setZero();
          } else {
            const Eigen::RowVector3d g = scale_ * slope * gradient.transpose() * dpix;
            j = g * dp;
          }
        }
        ++row;
      }
    }
  });
  return true;
}

ContourTerm::ContourTerm(const TermContext& context, std::vector<const MaskField*> fields,
                         std::vector<RimVertex> rim, std::vector<OutlineMatch> matches,
                         double rim_weight, double cover_weight, double huber_px)
    : ModelTerm(context, static_cast<int>(rim.size() + 2 * matches.size()), "contour"),
      fields_(std::move(fields)),
      rim_(std::move(rim)),
      matches_(std::move(matches)),
      huber_px_(huber_px) {
  rim_scale_ = std::sqrt(rim_weight / std::max<size_t>(1, rim_.size()));
  cover_scale_ = std::sqrt(cover_weight / std::max<size_t>(1, matches_.size()));
}

bool ContourTerm::Evaluate(double const* const* parameters, double* residuals,
                           double** jacobians) const {
  const ArticulatedModel& model = *context_.model;
  const int np = model.num_parameters();
  const ModelState state = PoseModel(parameters);
  double* jac_out = JacobianOut(jacobians);
  const int64_t num_rim = static_cast<int64_t>(rim_.size());
  const int64_t total = num_rim + static_cast<int64_t>(matches_.size());
  ParallelForRange(total, 64, [&](int64_t begin, int64_t end) {
    PointJacobian dp(3, np);
    for (int64_t i = begin; i < end; ++i) {
      const bool is_rim = i < num_rim;
      const int camera = is_rim ? rim_[i].camera : matches_[i - num_rim].camera;
      const int vertex = is_rim ? rim_[i].vertex : matches_[i - num_rim].vertex;
      const Vec3d p = model.Vertex(state, vertex, jac_out ? dp.data() : nullptr);
      Vec2d pixel;
      Eigen::Matrix<double, 2, 3> dpix;
      const bool in_front = ProjectWithJacobian((*context_.cameras)[camera], p, &pixel, &dpix);
      if (is_rim) {
        // The rim vertex onto the mask's outline.
        Vec2d gradient = Vec2d::Zero();
        double slope = 0, value = 0;
        if (in_front) {
          value = HuberResidual(SampleField(fields_[camera]->signed_distance, pixel, &gradient),
                                huber_px_, &slope);
        }
        residuals[i] = rim_scale_ * value;
        if (jac_out != nullptr) {
          RowJacobian j(jac_out + i * np, np);
          if (slope == 0) j.setZero();
          else j = (rim_scale_ * slope * gradient.transpose() * dpix) * dp;
        }
      } else {
        // The outline sample pulls its rim vertex.
        const int64_t row = num_rim + 2 * (i - num_rim);
        const Vec2d target = matches_[i - num_rim].pixel;
        for (int a = 0; a < 2; ++a) {
          double slope = 0, value = 0;
          if (in_front) value = HuberResidual(pixel[a] - target[a], huber_px_, &slope);
          residuals[row + a] = cover_scale_ * value;
          if (jac_out != nullptr) {
            RowJacobian j(jac_out + (row + a) * np, np);
            if (slope == 0) j.setZero();
            else j = (cover_scale_ * slope * dpix.row(a)) * dp;
          }
        }
      }
    }
  });
  return true;
}

}  // namespace vbc
