// ModelTerm, PointTerm, MarkerTerm and PriorTerm (energy_terms.h).
#include <algorithm>
#include <cmath>

#include "vbc/tracking/energy_terms.h"
#include "vbc/tracking/projection.h"

namespace vbc {
namespace {
using RowJacobian = Eigen::Map<Eigen::Matrix<double, 1, Eigen::Dynamic>>;
using PointJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;
}  // namespace

ModelTerm::ModelTerm(const TermContext& context, int num_residuals, std::string name)
    : context_(context), name_(std::move(name)) {
  set_num_residuals(num_residuals);
  mutable_parameter_block_sizes()->push_back(context.model->num_parameters());
}

ModelState ModelTerm::PoseModel(double const* const* parameters) const {
  ModelState state;
  context_.model->Evaluate(parameters[0], *context_.base, &state);
  return state;
}

namespace {
// sqrt(weight / total target weight): a term's share of the energy whatever its target count.
template <typename Target>
double ShareScale(const std::vector<Target>& targets, double weight) {
  double total = 0;
  for (const Target& t : targets) total += t.weight;
  return std::sqrt(weight / std::max(1e-9, total));
}
}  // namespace

PointTerm::PointTerm(const TermContext& context, std::vector<PointTarget> targets, double weight,
                     double sigma_px, double huber_px, std::string name)
    : ModelTerm(context, 2 * static_cast<int>(targets.size()), std::move(name)),
      targets_(std::move(targets)),
      sigma_px_(sigma_px),
      huber_px_(huber_px) {
  scale_ = ShareScale(targets_, weight);
}

bool PointTerm::Evaluate(double const* const* parameters, double* residuals,
                         double** jacobians) const {
  const ArticulatedModel& model = *context_.model;
  const int np = model.num_parameters();
  const ModelState state = PoseModel(parameters);
  double* jac_out = JacobianOut(jacobians);
  PointJacobian dp(3, np);
  for (size_t i = 0; i < targets_.size(); ++i) {
    const PointTarget& t = targets_[i];
    double* jac = jac_out ? dp.data() : nullptr;
    const Vec3d p = t.is_joint ? model.Joint(state, t.index, jac) : model.Vertex(state, t.index, jac);
    Vec2d pixel;
    Eigen::Matrix<double, 2, 3> dpix;
    const bool in_front = ProjectWithJacobian((*context_.cameras)[t.camera], p, &pixel, &dpix);
    const double s = scale_ * std::sqrt(t.weight);
    for (int a = 0; a < 2; ++a) {
      const int row = static_cast<int>(2 * i + a);
      double slope = 0, value = 0;
      if (in_front) value = HuberResidual((pixel[a] - t.pixel[a]) / sigma_px_, huber_px_ / sigma_px_, &slope);
      residuals[row] = s * value;
      if (jac_out != nullptr) {
        RowJacobian j(jac_out + static_cast<int64_t>(row) * np, np);
        if (slope == 0) j.setZero();
        else j = (s * slope / sigma_px_ * dpix.row(a)) * dp;
      }
    }
  }
  return true;
}

MarkerTerm::MarkerTerm(const TermContext& context, std::vector<MarkerTarget> targets,
                       double weight, double sigma_m, double huber_m)
    : ModelTerm(context, 3 * static_cast<int>(targets.size()), "markers"),
      targets_(std::move(targets)),
      sigma_m_(sigma_m),
      huber_m_(huber_m) {
  scale_ = ShareScale(targets_, weight);
}

bool MarkerTerm::Evaluate(double const* const* parameters, double* residuals,
                          double** jacobians) const {
  const ArticulatedModel& model = *context_.model;
  const int np = model.num_parameters();
  const ModelState state = PoseModel(parameters);
  double* jac_out = JacobianOut(jacobians);
  PointJacobian dp(3, np);
  for (size_t i = 0; i < targets_.size(); ++i) {
    const MarkerTarget& t = targets_[i];
    const Vec3d p = model.Joint(state, t.joint, jac_out ? dp.data() : nullptr);
    const double s = scale_ * std::sqrt(t.weight);
    for (int a = 0; a < 3; ++a) {
      const int row = static_cast<int>(3 * i + a);
      double slope = 0;
      const double value = HuberResidual((p[a] - t.position[a]) / sigma_m_, huber_m_ / sigma_m_, &slope);
      residuals[row] = s * value;
      if (jac_out != nullptr) {
        RowJacobian(jac_out + static_cast<int64_t>(row) * np, np) = (s * slope / sigma_m_) * dp.row(a);
      }
    }
  }
  return true;
}

PriorTerm::PriorTerm(const TermContext& context, std::vector<double> prediction,
                     std::vector<double> sigma, double weight, std::string name)
    : ModelTerm(context, static_cast<int>(prediction.size()), std::move(name)),
      prediction_(std::move(prediction)),
      sigma_(std::move(sigma)),
      weight_(weight) {}

bool PriorTerm::Evaluate(double const* const* parameters, double* residuals,
                         double** jacobians) const {
  const int n = static_cast<int>(prediction_.size());
  const double s = std::sqrt(weight_);
  for (int i = 0; i < n; ++i) residuals[i] = s * (parameters[0][i] - prediction_[i]) / sigma_[i];
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    std::fill(jacobians[0], jacobians[0] + static_cast<int64_t>(n) * n, 0.0);
    for (int i = 0; i < n; ++i) jacobians[0][static_cast<int64_t>(i) * n + i] = s / sigma_[i];
  }
  return true;
}

}  // namespace vbc
