// CollisionTerm (energy_terms.h).
#include <algorithm>
#include <cmath>

#include "vbc/tracking/energy_terms.h"

namespace vbc {

CollisionTerm::CollisionTerm(const TermContext& context, std::vector<int> vertices, int from,
                             int to, double radius_m, double weight)
    : ModelTerm(context, static_cast<int>(vertices.size()), "collision"),
      vertices_(std::move(vertices)),
      from_(from),
      to_(to),
      radius_m_(radius_m) {
  // Scaled as if every tenth vertex were in: a few points deep inside weigh what they should.
  scale_ = std::sqrt(weight / std::max<size_t>(1, vertices_.size() / 10)) / 0.01;
}

bool CollisionTerm::Evaluate(double const* const* parameters, double* residuals,
                             double** jacobians) const {
  const ArticulatedModel& model = *context_.model;
  const int np = model.num_parameters();
  const ModelState state = PoseModel(parameters);
  const Vec3d a = model.Joint(state, from_), b = model.Joint(state, to_);
  const Vec3d axis = b - a;
  const double length2 = std::max(1e-12, axis.squaredNorm());
  double* jac_out = JacobianOut(jacobians);
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> dp(3, np);
  for (size_t i = 0; i < vertices_.size(); ++i) {
    const Vec3d p = model.Vertex(state, vertices_[i], jac_out ? dp.data() : nullptr);
    const double t = std::clamp((p - a).dot(axis) / length2, 0.0, 1.0);
    const Vec3d off = p - (a + t * axis);
    const double d = off.norm();
    const double depth = std::max(0.0, radius_m_ - d);
    residuals[i] = scale_ * depth;
    if (jac_out != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 1, Eigen::Dynamic>> row(jac_out + static_cast<int64_t>(i) * np, np);
      if (depth <= 0 || d < 1e-9) {
        row.setZero();
      } else {
        row = (-scale_ / d) * off.transpose() * dp;  // d(depth)/dp = -off / |off|
      }
    }
  }
  return true;
}

}  // namespace vbc
