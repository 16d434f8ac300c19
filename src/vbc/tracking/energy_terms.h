// The terms of the tracking energy (paper §4, after Gall et al. 2009), each a Ceres cost function
// over one parameter block: the pose parameter vector of pose_parameters.h. Jacobians are
// analytic, through linear blend skinning (articulated_model.h) and the camera projection.
//
// Each term is scaled by sqrt(weight / count), so its share of the energy is weight x the mean of
// its squared (robust) residuals whatever the number of samples. Robust terms use Huber's cost.
//
//  SilhouetteTerm  model -> mask: every sampled vertex must project onto the actor's mask in every
//                  camera that sees the actor (residual: distance to the mask, px).
//  ContourTerm     both ways along the outlines: the model's rim vertices to the mask outline
//                  (signed distance, px), and each mask outline sample to its nearest projected
//                  rim vertex (px): mask pixels the model does not cover pull the model out.
//  PointTerm       projected points to 2D targets: keypoints (joints), optical-flow targets of
//                  surface points (vertices) between consecutive frames (the appearance term).
//  MarkerTerm      joints to 3D markers (m).
//  PriorTerm       the parameters to a prediction (constant velocity), per-parameter sigmas.
//  ColourTerm      visible sampled vertices onto their reference colour (surface_colours.h):
//                  the image's colour where a vertex projects, against the colour the sequence
//                  has seen it with (residual: colour difference / sigma, per channel).
//  CollisionTerm   arm vertices out of the trunk: a capsule inside the trunk (pelvis to neck)
//                  that hands and forearms must not enter (silhouettes cannot tell an arm folded
//                  into the body from one hanging beside it). Residual: depth inside, m.
#pragma once

#include <string>
#include <vector>

#include <ceres/ceres.h>

#include "vbc/camera/camera.h"
#include "vbc/tracking/articulated_model.h"
#include "vbc/tracking/mask_field.h"

namespace vbc {

// What every term evaluates against: the model, the base pose of the joints that are not free,
// and the cameras.
struct TermContext {
  const ArticulatedModel* model = nullptr;
  const Pose* base = nullptr;
  const std::vector<Camera>* cameras = nullptr;
};

class ModelTerm : public ceres::CostFunction {
 public:
  ModelTerm(const TermContext& context, int num_residuals, std::string name);
  const std::string& name() const { return name_; }

 protected:
  // The model posed by the parameter block, and where the Jacobian goes (null: residuals only).
  ModelState PoseModel(double const* const* parameters) const;
  static double* JacobianOut(double** jacobians) { return jacobians != nullptr ? jacobians[0] : nullptr; }

  TermContext context_;
  std::string name_;
};

class SilhouetteTerm : public ModelTerm {
 public:
  // `fields[c]` null for cameras left out (no mask, or the actor not seen).
  SilhouetteTerm(const TermContext& context, std::vector<const MaskField*> fields,
                 std::vector<int> vertices, double weight, double huber_px);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::vector<const MaskField*> fields_;
  std::vector<int> vertices_;
  int num_cameras_used_ = 0;
  double scale_ = 1, huber_px_ = 1;
};

// A mask outline sample matched to the rim vertex whose projection is nearest.
struct OutlineMatch {
  int camera = 0;
  int vertex = 0;
  Vec2d pixel = Vec2d::Zero();
};
struct RimVertex {
  int camera = 0;
  int vertex = 0;
};

class ContourTerm : public ModelTerm {
 public:
  ContourTerm(const TermContext& context, std::vector<const MaskField*> fields,
              std::vector<RimVertex> rim, std::vector<OutlineMatch> matches, double rim_weight,
              double cover_weight, double huber_px);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::vector<const MaskField*> fields_;
  std::vector<RimVertex> rim_;
  std::vector<OutlineMatch> matches_;
  double rim_scale_ = 1, cover_scale_ = 1, huber_px_ = 1;
};

// A 2D target for a model point: a skeleton joint (keypoints) or a mesh vertex (flow).
struct PointTarget {
  int camera = 0;
  bool is_joint = false;
  int index = 0;         // skeleton joint or mesh vertex
  Vec2d pixel = Vec2d::Zero();
  double weight = 1;     // e.g. keypoint confidence
};

class PointTerm : public ModelTerm {
 public:
  PointTerm(const TermContext& context, std::vector<PointTarget> targets, double weight,
            double sigma_px, double huber_px, std::string name);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::vector<PointTarget> targets_;
  double scale_ = 1, sigma_px_ = 1, huber_px_ = 1;
};

struct MarkerTarget {
  int joint = 0;  // skeleton joint
  Vec3d position = Vec3d::Zero();
  double weight = 1;
};

class MarkerTerm : public ModelTerm {
 public:
  MarkerTerm(const TermContext& context, std::vector<MarkerTarget> targets, double weight,
             double sigma_m, double huber_m);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::vector<MarkerTarget> targets_;
  double scale_ = 1, sigma_m_ = 1, huber_m_ = 1;
};

class PriorTerm : public ModelTerm {
 public:
  // Residual i = sqrt(weight) (x_i - prediction_i) / sigma_i.
  PriorTerm(const TermContext& context, std::vector<double> prediction, std::vector<double> sigma,
            double weight, std::string name = "prior");
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::vector<double> prediction_, sigma_;
  double weight_ = 1;
};

// A vertex a camera sees at the outer iteration's pose, with the colour it should have there.
struct ColourSample {
  int camera = 0;
  int vertex = 0;
  Vec3f reference = Vec3f::Zero();
};

class ColourTerm : public ModelTerm {
 public:
  // `images[c]`: CV_32FC3 colour image of camera c (surface_colours.h ColourImage).
  ColourTerm(const TermContext& context, std::vector<const cv::Mat*> images,
             std::vector<ColourSample> samples, double weight, double sigma, double huber);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::vector<const cv::Mat*> images_;
  std::vector<ColourSample> samples_;
  double scale_ = 1, sigma_ = 1, huber_ = 1;
};

class CollisionTerm : public ModelTerm {
 public:
  // `vertices`: the arm vertices checked; the capsule runs between skeleton joints `from` and
  // `to` with `radius_m`. The capsule's own motion is left out of the Jacobian (the trunk is
  // what the silhouettes fix best).
  CollisionTerm(const TermContext& context, std::vector<int> vertices, int from, int to,
                double radius_m, double weight);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::vector<int> vertices_;
  int from_ = 0, to_ = 0;
  double radius_m_ = 0, scale_ = 1;
};

}  // namespace vbc
