// ColourTerm (energy_terms.h).
#include <cmath>

#include "vbc/tracking/energy_terms.h"
#include "vbc/tracking/projection.h"
#include "vbc/tracking/surface_colours.h"
#include "vbc/util/parallel.h"

namespace vbc {
namespace {
using RowJacobian = Eigen::Map<Eigen::Matrix<double, 1, Eigen::Dynamic>>;
using PointJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;
}  // namespace

ColourTerm::ColourTerm(const TermContext& context, std::vector<const cv::Mat*> images,
                       std::vector<ColourSample> samples, double weight, double sigma,
                       double huber)
    : ModelTerm(context, 3 * static_cast<int>(samples.size()), "colour"),
      images_(std::move(images)),
      samples_(std::move(samples)),
      sigma_(sigma),
      huber_(huber) {
  scale_ = std::sqrt(weight / std::max<size_t>(1, samples_.size()));
}

bool ColourTerm::Evaluate(double const* const* parameters, double* residuals,
                          double** jacobians) const {
  const ArticulatedModel& model = *context_.model;
  const int np = model.num_parameters();
  const ModelState state = PoseModel(parameters);
  double* jac_out = JacobianOut(jacobians);
  ParallelForRange(static_cast<int64_t>(samples_.size()), 64, [&](int64_t begin, int64_t end) {
    PointJacobian dp(3, np);
    for (int64_t i = begin; i < end; ++i) {
      const ColourSample& s = samples_[i];
      const Vec3d p = model.Vertex(state, s.vertex, jac_out ? dp.data() : nullptr);
      Vec2d pixel;
      Eigen::Matrix<double, 2, 3> dpix;
      Vec3d colour = Vec3d::Zero();
      Eigen::Matrix<double, 3, 2> gradient = Eigen::Matrix<double, 3, 2>::Zero();
      const bool seen = ProjectWithJacobian((*context_.cameras)[s.camera], p, &pixel, &dpix) &&
                        SampleColour(*images_[s.camera], pixel, &colour, &gradient);
      for (int k = 0; k < 3; ++k) {
        const int64_t row = 3 * i + k;
        double slope = 0, value = 0;
        if (seen) value = HuberResidual((colour[k] - s.reference[k]) / sigma_, huber_, &slope);
        residuals[row] = scale_ * value;
        if (jac_out != nullptr) {
          RowJacobian j(jac_out + row * np, np);
          if (slope == 0) j.setZero();
          else j = (scale_ * slope / sigma_ * gradient.row(k) * dpix) * dp;
        }
      }
    }
  });
  return true;
}

}  // namespace vbc
