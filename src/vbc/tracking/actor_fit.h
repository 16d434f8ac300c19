// Actor fitting (issue 23, item 3): the template actor's bone lengths and girths (actor_shape.h)
// adapted to the person a multi-view database shows, from the silhouettes of a few time steps (and
// 2D keypoints when given).
//
// Alternates two steps over the chosen time steps:
//  pose step   each time step tracked with the current shape (the first time by the global
//              search of initialization.h, then by FrameTracker::Fit from the previous pose);
//  shape step  the poses moved onto each candidate shape (joint rotations kept, the root moved so
//              that the pelvis stays where it is: the trunk is what a pose step places best) and
//              refitted briefly (a bent knee fitted to a too long leg would otherwise hide the
//              leg's length), a pattern search in log-scale
//              over the shape parameters that minimizes the mean silhouette mismatch (1 - IoU over
//              every camera and time step) plus a prior toward scale 1, within bounds. Its
//              directions are the overall length and the overall girth first (height before
//              proportions), then each parameter.
// Before the rounds, a height search: the start shape at a few overall heights, each judged by
// global searches from scratch. (Judged by the shape step, from poses tracked with one height, the
// shorter shapes always lose: the poses favour the height they were tracked with.)
// With keypoints, the limbs' lengths start from the median distances between triangulated joints.
#pragma once

#include <functional>
#include <utility>
#include <vector>

#include "vbc/camera/camera.h"
#include "vbc/tracking/actor_shape.h"
#include "vbc/tracking/frame_tracker.h"

namespace vbc {

struct ActorFitOptions {
  int rounds = 3;                    // pose and shape steps alternated, >= 1
  double min_scale = 0.7;            // lower bound of every scale, in (0, 1]
  double max_scale = 1.4;            // upper bound of every scale, >= 1
  double prior_weight = 0.01;        // weight of sum(log(scale)^2) against the mean (1 - IoU), >= 0
  double initial_step = 0.08;        // the pattern search's first step, log-scale, > 0
  double final_step = 0.015;         // it stops when the step falls below this, log-scale, > 0
  int max_sweeps = 2;                // sweeps over the directions per step size, >= 1
  double min_improvement = 1e-4;     // a move must lower the cost by more than this, >= 0
  int max_evaluations = 150;         // shape evaluations per shape step, >= 1
  int refit_solver_iterations = 4;   // in the shape step, every candidate shape's poses refitted
                                     // briefly (Levenberg-Marquardt iterations, one outer
                                     // iteration) before its IoU is read, so that a limb's bend
                                     // cannot stand in for its length; 0 = poses fixed, >= 0
  int search_outer_iterations = 2;   // the first pose step's global search, >= 1
  int refit_outer_iterations = 2;    // the later pose steps' fits, >= 1
  // Before the rounds, the start shape's lengths all multiplied by each of these, every time step
  // tracked from a global search with each, and the best kept (mismatch plus prior): the
  // pattern search, whose poses were tracked with one height, cannot see another (empty = none;
  // each in [min_scale, max_scale]).
  std::vector<double> height_factors = {0.92, 0.96, 1.0, 1.04, 1.08};
  TrackerOptions tracker;            // the pose steps' tracker
  // Throws InputError naming the field, the value and the rule.
  void Check() const;
};

// The poses of the chosen time steps, as parameter vectors of the template's parameterization
// (they apply to every shape of it: shapes keep joints and rest rotations), with the shape they
// were fitted with.
struct ShapePoses {
  ActorShape shape;
  std::vector<std::vector<double>> x;  // per time step
};

// What the shape step minimizes: the mean of (1 - silhouette IoU) over the time steps and the
// cameras that see the actor, of the template with a shape in the poses (moved onto the shape and
// refitted briefly when options.refit_solver_iterations > 0).
class ShapeObjective {
 public:
  ShapeObjective(const ActorFitOptions& options, const ActorShaper& shaper,
                 const std::vector<Camera>& cameras,
                 const std::vector<FrameObservation>& observations, const ShapePoses& poses);
  // The mismatch alone, and with the prior.
  double Mismatch(const ActorShape& shape) const;
  double Cost(const ActorShape& shape) const;

 private:
  const ActorFitOptions* options_;
  const ActorShaper* shaper_;
  const std::vector<Camera>* cameras_;
  const std::vector<FrameObservation>* observations_;
  std::vector<Pose> poses_;             // per time step, for `reference_`
  Skeleton reference_;                  // the skeleton of the poses' shape
};

// One shape step from `*shape`; returns the cost reached. `evaluations` (may be null) counts.
double OptimizeShape(const ActorFitOptions& options, const ShapeObjective& objective,
                     ActorShape* shape, int* evaluations = nullptr);

// Parameters of `x` (fitted with skeleton `from`) for skeleton `to`: the root moved so that the
// pelvis stays where it is.
std::vector<double> PoseForSkeleton(const Actor& actor, const PoseParameterization& param,
                                    const Skeleton& from, const Skeleton& to,
                                    std::vector<double> x);

// Limb lengths from 3D joints per time step (skeleton joint -> world position): each of upper
// arm, forearm, thigh and shin scaled by the median ratio of its joints' distance to the
// template's (left and right pooled); every other length by the median of those four. Limbs
// without measurements keep scale 1.
ActorShape ShapeFromJoints(const Actor& actor,
                           const std::vector<std::vector<std::pair<int, Vec3d>>>& joints);

struct ActorFitResult {
  ActorShape shape;
  double iou_before = 0;              // mean silhouette IoU, the template tracked
  double iou_after = 0;               // the same with the fitted shape
  std::vector<double> iou_per_round;  // after each round's pose step
  int evaluations = 0;                // shape evaluations, all shape steps
  double height_factor = 1;           // the height search's choice (ActorFitOptions::height_factors)
  std::vector<double> height_mismatch;  // per height factor: mean (1 - IoU) from the global searches
  ShapePoses poses;                   // the last pose step's
};

// Fits the shape of `shaper`'s template to `observations` (each seen by at least
// options.tracker.min_cameras cameras), starting from `initial`. `progress` (may be empty) is
// called once per time step tracked and once per shape step.
ActorFitResult FitActorShape(const ActorFitOptions& options, const ActorShaper& shaper,
                             const std::vector<Camera>& cameras,
                             const std::vector<FrameObservation>& observations,
                             const ActorShape& initial, const std::function<void()>& progress);

// The height search FitActorShape starts with (ActorFitOptions::height_factors): `*shape`'s
// lengths times each factor, every time step tracked from a global search (result->poses reused
// for the shape they were tracked with, when they hold every time step); the best by mismatch
// plus prior becomes `*shape`, its poses result->poses; result->height_factor and
// height_mismatch say what was found. `progress` (may be empty) is called once per time step and
// factor.
void SearchHeight(const ActorFitOptions& options, const ActorShaper& shaper, const std::vector<Camera>& cameras,
                  const std::vector<FrameObservation>& observations, const std::function<void()>& progress,
                  ActorShape* shape, ActorFitResult* result);

// Calls to `progress` FitActorShape makes for `num_observations` time steps.
int ActorFitProgressSteps(const ActorFitOptions& options, int num_observations);

}  // namespace vbc
