#include "vbc/tracking/actor_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vbc/tracking/initialization.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"

namespace vbc {

void ActorFitOptions::Check() const {
  tracker.Check();
  if (rounds < 1) VBC_THROW_INPUT("actor fit: rounds = {}: must be >= 1", rounds);
  if (!(min_scale > 0 && min_scale <= 1)) VBC_THROW_INPUT("actor fit: min_scale = {}: must be in (0, 1]", min_scale);
  if (!(max_scale >= 1)) VBC_THROW_INPUT("actor fit: max_scale = {}: must be >= 1", max_scale);
  if (!(prior_weight >= 0)) VBC_THROW_INPUT("actor fit: prior_weight = {}: must be >= 0", prior_weight);
  if (!(initial_step > 0)) VBC_THROW_INPUT("actor fit: initial_step = {}: must be > 0", initial_step);
  if (!(final_step > 0)) VBC_THROW_INPUT("actor fit: final_step = {}: must be > 0", final_step);
  if (max_sweeps < 1) VBC_THROW_INPUT("actor fit: max_sweeps = {}: must be >= 1", max_sweeps);
  if (!(min_improvement >= 0)) VBC_THROW_INPUT("actor fit: min_improvement = {}: must be >= 0", min_improvement);
  if (max_evaluations < 1) VBC_THROW_INPUT("actor fit: max_evaluations = {}: must be >= 1", max_evaluations);
  if (refit_solver_iterations < 0) VBC_THROW_INPUT("actor fit: refit_solver_iterations = {}: must be >= 0", refit_solver_iterations);
  if (search_outer_iterations < 1) VBC_THROW_INPUT("actor fit: search_outer_iterations = {}: must be >= 1", search_outer_iterations);
  if (refit_outer_iterations < 1) VBC_THROW_INPUT("actor fit: refit_outer_iterations = {}: must be >= 1", refit_outer_iterations);
  for (double f : height_factors) {
    if (!(f >= min_scale && f <= max_scale))
      VBC_THROW_INPUT("actor fit: height_factors has {}: must be in [min_scale, max_scale] = [{}, {}]", f, min_scale, max_scale);
  }
}

namespace {

// The root translation that keeps the pelvis of `pose` in place when skeleton `from` becomes `to`
// (the trunk, the largest part of the silhouettes, is what a pose step places best).
Vec3d AnchorShift(const Actor& actor, const Skeleton& from, const Skeleton& to, const Pose& pose) {
  const int pelvis = actor.canonical_joints[static_cast<int>(CanonicalJoint::kPelvis)];
  const std::vector<Rigid3d> a = ForwardKinematics(from, pose), b = ForwardKinematics(to, pose);
  return a[pelvis].translation() - b[pelvis].translation();
}

// The shape prior: sum of log(scale)^2.
double PriorOf(const ActorShape& shape) {
  double prior = 0;
  for (double s : shape.scales) prior += std::log(s) * std::log(s);
  return prior;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

std::vector<double> PoseForSkeleton(const Actor& actor, const PoseParameterization& param,
                                    const Skeleton& from, const Skeleton& to, std::vector<double> x) {
  const Pose pose = PoseFromParameters(param, x.data(), RestPose(actor.skeleton));
  const Vec3d shift = AnchorShift(actor, from, to, pose);
  for (int k = 0; k < 3; ++k) x[k] += shift[k];
  return x;
}

ShapeObjective::ShapeObjective(const ActorFitOptions& options, const ActorShaper& shaper,
                               const std::vector<Camera>& cameras,
                               const std::vector<FrameObservation>& observations, const ShapePoses& poses)
    : options_(&options), shaper_(&shaper), cameras_(&cameras), observations_(&observations) {
  VBC_CHECK_OP(observations.size(), ==, poses.x.size());
  const Actor& actor = shaper.actor();
  const PoseParameterization param = MakePoseParameterization(actor);
  for (const std::vector<double>& x : poses.x) poses_.push_back(PoseFromParameters(param, x.data(), RestPose(actor.skeleton)));
  Actor reference = actor;
  shaper.Apply(poses.shape, &reference);
  reference_ = std::move(reference.skeleton);
}

double ShapeObjective::Mismatch(const ActorShape& shape) const {
  Actor shaped = shaper_->actor();
  shaper_->Apply(shape, &shaped);
  TrackerOptions tracker_options = options_->tracker;
  if (options_->refit_solver_iterations > 0) tracker_options.solver_iterations = options_->refit_solver_iterations;
  const FrameTracker tracker(tracker_options, shaped, *cameras_);
  const PoseParameterization& param = tracker.parameterization();
  double sum = 0;
  for (size_t f = 0; f < poses_.size(); ++f) {
    Pose pose = poses_[f];
    pose.root_translation += AnchorShift(shaped, reference_, shaped.skeleton, pose);
    double mean_iou = 0;
    if (options_->refit_solver_iterations > 0) {
      mean_iou = tracker.Fit((*observations_)[f], ParametersFromPose(param, pose), nullptr, {}, 1).mean_iou;
    } else {
      tracker.SilhouetteIou((*observations_)[f], pose, &mean_iou);
    }
    sum += 1 - mean_iou;
  }
  return poses_.empty() ? 0 : sum / poses_.size();
}

double ShapeObjective::Cost(const ActorShape& shape) const {
  return Mismatch(shape) + options_->prior_weight * PriorOf(shape);
}

double OptimizeShape(const ActorFitOptions& options, const ShapeObjective& objective, ActorShape* shape,
                     int* evaluations) {
  constexpr int n = ActorShape::kNumParameters;
  // Search directions in log-scale: all lengths, all girths, then each parameter alone.
  std::vector<std::array<double, n>> directions(2 + n);
  for (std::array<double, n>& d : directions) d.fill(0);
  for (int k = 0; k < n; ++k) directions[k < kNumLengthGroups ? 0 : 1][k] = 1;
  for (int k = 0; k < n; ++k) directions[2 + k][k] = 1;

  const double lo = std::log(options.min_scale), hi = std::log(options.max_scale);
  std::array<double, n> theta;
  for (int k = 0; k < n; ++k) theta[k] = std::clamp(std::log(shape->scales[k]), lo, hi);
  const auto shape_of = [](const std::array<double, n>& t) {
    ActorShape s;
    for (int k = 0; k < n; ++k) s.scales[k] = std::exp(t[k]);
    return s;
  };
  double best = objective.Cost(shape_of(theta));
  int count = 1;
  for (double step = options.initial_step; step >= options.final_step && count < options.max_evaluations; step /= 2) {
    // Sweeps over the directions at this step while one helps (at most `max_sweeps`).
    bool improved = true;
    for (int sweep = 0; improved && sweep < options.max_sweeps && count < options.max_evaluations; ++sweep) {
      improved = false;
      for (const std::array<double, n>& d : directions) {
        // Both signs; a step that helps is taken again while it helps.
        for (double sign : {1.0, -1.0}) {
          bool moved = false;
          while (count < options.max_evaluations) {
            std::array<double, n> candidate = theta;
            bool changed = false;
            for (int k = 0; k < n; ++k) {
              candidate[k] = std::clamp(theta[k] + sign * step * d[k], lo, hi);
              changed = changed || candidate[k] != theta[k];
            }
            if (!changed) break;
            const double cost = objective.Cost(shape_of(candidate));
            ++count;
            if (!(cost < best - options.min_improvement)) break;
            best = cost;
            theta = candidate;
            moved = improved = true;
          }
          if (moved) break;
        }
      }
    }
  }
  *shape = shape_of(theta);
  if (evaluations != nullptr) *evaluations += count;
  return best;
}

ActorShape ShapeFromJoints(const Actor& actor, const std::vector<std::vector<std::pair<int, Vec3d>>>& joints) {
  using C = CanonicalJoint;
  struct Limb {
    LengthGroup group;
    C from[2], to[2];
  };
  const Limb limbs[] = {
      {LengthGroup::kUpperArm, {C::kLeftShoulder, C::kRightShoulder}, {C::kLeftElbow, C::kRightElbow}},
      {LengthGroup::kForearm, {C::kLeftElbow, C::kRightElbow}, {C::kLeftWrist, C::kRightWrist}},
      {LengthGroup::kThigh, {C::kLeftHip, C::kRightHip}, {C::kLeftKnee, C::kRightKnee}},
      {LengthGroup::kShin, {C::kLeftKnee, C::kRightKnee}, {C::kLeftAnkle, C::kRightAnkle}},
  };
  const std::vector<Vec3d> rest = JointPositions(RestWorldFromJoint(actor.skeleton));
  ActorShape shape;
  std::vector<double> limb_ratios;
  for (const Limb& limb : limbs) {
    std::vector<double> ratios;
    for (const std::vector<std::pair<int, Vec3d>>& frame : joints) {
      for (int side = 0; side < 2; ++side) {
        const int a = actor.canonical_joints[static_cast<int>(limb.from[side])];
        const int b = actor.canonical_joints[static_cast<int>(limb.to[side])];
        const auto pa = std::find_if(frame.begin(), frame.end(), [&](const auto& p) { return p.first == a; });
        const auto pb = std::find_if(frame.begin(), frame.end(), [&](const auto& p) { return p.first == b; });
        const double template_length = (rest[a] - rest[b]).norm();
        if (pa == frame.end() || pb == frame.end() || template_length < 1e-6) continue;
        ratios.push_back((pa->second - pb->second).norm() / template_length);
      }
    }
    if (ratios.empty()) continue;
    shape.length(limb.group) = Median(ratios);
    limb_ratios.push_back(shape.length(limb.group));
  }
  if (limb_ratios.empty()) return shape;
  const double overall = Median(limb_ratios);
  for (LengthGroup g : {LengthGroup::kSpine, LengthGroup::kNeck, LengthGroup::kHead, LengthGroup::kClavicle,
                        LengthGroup::kHand, LengthGroup::kFoot})
    shape.length(g) = overall;
  return shape;
}

int ActorFitProgressSteps(const ActorFitOptions& options, int num_observations) {
  return num_observations * (1 + static_cast<int>(options.height_factors.size())) +
         options.rounds * (num_observations + 1);
}

void SearchHeight(const ActorFitOptions& options, const ActorShaper& shaper, const std::vector<Camera>& cameras,
                  const std::vector<FrameObservation>& observations, const std::function<void()>& progress,
                  ActorShape* shape, ActorFitResult* result) {
  if (options.height_factors.empty()) return;
  const int num_frames = static_cast<int>(observations.size());
  double best_cost = std::numeric_limits<double>::infinity();
  ShapePoses best;
  for (double factor : options.height_factors) {
    ActorShape candidate = *shape;
    for (int k = 0; k < kNumLengthGroups; ++k)
      candidate.scales[k] = std::clamp(candidate.scales[k] * factor, options.min_scale, options.max_scale);
    ShapePoses poses{candidate, std::vector<std::vector<double>>(num_frames)};
    double mismatch = 0;
    if (candidate.scales == result->poses.shape.scales && static_cast<int>(result->poses.x.size()) == num_frames) {
      poses = result->poses;  // FitActorShape's template search: iou_before is their mean IoU
      mismatch = 1 - result->iou_before;
      for (int f = 0; f < num_frames; ++f) {
        if (progress) progress();
      }
    } else {
      Actor shaped = shaper.actor();
      shaper.Apply(candidate, &shaped);
      const FrameTracker tracker(options.tracker, shaped, cameras);
      for (int f = 0; f < num_frames; ++f) {
        const FrameFit fit = GlobalSearch(tracker, observations[f], {}, options.search_outer_iterations);
        poses.x[f] = fit.x;
        mismatch += (1 - fit.mean_iou) / num_frames;
        if (progress) progress();
      }
    }
    result->height_mismatch.push_back(mismatch);
    const double cost = mismatch + options.prior_weight * PriorOf(candidate);
    VBC_LOG_DEBUG("actor fit: height x{:.3f}: mismatch {:.4f}, cost {:.4f}", factor, mismatch, cost);
    if (cost < best_cost) best_cost = cost, best = std::move(poses), result->height_factor = factor;
  }
  *shape = best.shape;
  result->poses = std::move(best);
}

ActorFitResult FitActorShape(const ActorFitOptions& options, const ActorShaper& shaper,
                             const std::vector<Camera>& cameras,
                             const std::vector<FrameObservation>& observations, const ActorShape& initial,
                             const std::function<void()>& progress) {
  options.Check();
  const auto advance = [&] {
    if (progress) progress();
  };
  const int num_frames = static_cast<int>(observations.size());
  ActorFitResult result;
  Actor shaped = shaper.actor();
  const PoseParameterization param = MakePoseParameterization(shaped);

  // The template tracked from a global search: the poses the first shape step starts from.
  result.poses.x.resize(num_frames);
  {
    const FrameTracker tracker(options.tracker, shaped, cameras);
    for (int f = 0; f < num_frames; ++f) {
      const FrameFit fit = GlobalSearch(tracker, observations[f], {}, options.search_outer_iterations);
      result.poses.x[f] = fit.x;
      result.iou_before += fit.mean_iou / num_frames;
      VBC_LOG_DEBUG("actor fit: time step {} tracked with the template, silhouette IoU {:.3f}", f, fit.mean_iou);
      advance();
    }
  }

  ActorShape shape = initial;
  SearchHeight(options, shaper, cameras, observations, advance, &shape, &result);
  // The poses are now of the shape the search kept: the first round moves them from there.
  shaper.Apply(shape, &shaped);
  for (int round = 0; round < options.rounds; ++round) {
    const ShapeObjective objective(options, shaper, cameras, observations, result.poses);
    const double start_cost = objective.Cost(shape);
    const double cost = OptimizeShape(options, objective, &shape, &result.evaluations);
    VBC_LOG_DEBUG("actor fit: round {}: shape step cost {:.4f} -> {:.4f}, {}", round, start_cost, cost, shape.ToJson().dump());
    advance();
    // The time steps tracked again with the new shape, from their poses moved onto it.
    const Skeleton before = shaped.skeleton;
    shaper.Apply(shape, &shaped);
    const FrameTracker tracker(options.tracker, shaped, cameras);
    double iou = 0;
    for (int f = 0; f < num_frames; ++f) {
      const std::vector<double> x0 = PoseForSkeleton(shaped, param, before, shaped.skeleton, result.poses.x[f]);
      const FrameFit fit = tracker.Fit(observations[f], x0, nullptr, {}, options.refit_outer_iterations);
      result.poses.x[f] = fit.x;
      iou += fit.mean_iou / num_frames;
      VBC_LOG_DEBUG("actor fit: round {}: time step {} tracked again, silhouette IoU {:.3f}", round, f, fit.mean_iou);
      advance();
    }
    result.poses.shape = shape;
    result.iou_per_round.push_back(iou);
  }
  result.shape = shape;
  result.iou_after = result.iou_per_round.back();
  return result;
}

}  // namespace vbc
