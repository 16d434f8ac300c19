#include "vbc/tracking/initialization.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include <Eigen/Dense>

#include "vbc/util/exception.h"
#include "vbc/util/logging.h"

namespace vbc {

std::optional<Vec3d> VisualHullCentre(const FrameObservation& observation,
                                      const std::vector<Camera>& cameras) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Vec3d b = Vec3d::Zero();
  int rays = 0;
  for (size_t c = 0; c < cameras.size(); ++c) {
    const MaskField& field = observation.masks[c];
    if (field.empty()) continue;
    const Vec3d origin = cameras[c].CenterInWorld();
    const Vec3d d = cameras[c].UnprojectDirection(field.centroid);
    const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - d * d.transpose();
    a += p;
    b += p * origin;
    ++rays;
  }
  if (rays < 2) return std::nullopt;
  const Vec3d x = a.ldlt().solve(b);
  if (!x.allFinite()) return std::nullopt;
  return x;
}

namespace {
// The global search's coarse fits facing the other way than the best are fitted fully when their
// IoU is at most this far below the best's.
constexpr double kFacingAmbiguityIou = 0.05;

// The rest surface's centroid over evenly spaced samples (as a mask's centroid weighs the body;
// the mesh's own vertices crowd in the face and hands).
Vec3d SurfaceCentroid(const FrameTracker& tracker) {
  Vec3d c = Vec3d::Zero();
  for (int v : tracker.sample_vertices()) c += tracker.actor().mesh.positions[v].cast<double>();
  return c / std::max<size_t>(1, tracker.sample_vertices().size());
}

// The direction the pelvis faces in `pose` (its rest forward, +Z, turned), on the ground plane.
Vec3d Facing(const FrameTracker& tracker, const Pose& pose) {
  const Actor& actor = tracker.actor();
  const int pelvis = actor.canonical_joints[static_cast<int>(CanonicalJoint::kPelvis)];
  const Eigen::Matrix3d rest = RestWorldFromJoint(actor.skeleton)[pelvis].linear();
  const Eigen::Matrix3d posed = ForwardKinematics(actor.skeleton, pose)[pelvis].linear();
  Vec3d forward = posed * rest.transpose() * Vec3d::UnitZ();
  forward.y() = 0;
  return forward;
}
}  // namespace

std::vector<double> RestPoseAt(const FrameTracker& tracker, const Vec3d& centre, double yaw_rad) {
  const Actor& actor = tracker.actor();
  Pose pose = RestPose(actor.skeleton);
  const Vec3d centroid = SurfaceCentroid(tracker);
  const Vec3d root = pose.root_translation;
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(yaw_rad, Vec3d::UnitY()).toRotationMatrix();
  std::vector<double> x = ParametersFromPose(tracker.parameterization(), pose);
  const Vec3d t = centre - yaw * (centroid - root);
  for (int i = 0; i < 3; ++i) x[i] = t[i];
  // Arms hanging (the start most motions are nearest to, whatever the rest pose: A, T or other).
  SetArmsHanging(tracker, &x);
  const int pelvis = actor.canonical_joints[static_cast<int>(CanonicalJoint::kPelvis)];
  const int k = tracker.parameterization().block_of_joint[pelvis];
  if (k >= 0) {
    const int offset = PoseParameterization::RotationOffset(k);
    x[offset] = 0;
    x[offset + 1] = yaw_rad;
    x[offset + 2] = 0;
  }
  return x;
}

std::optional<std::vector<double>> RootFromJoints(const FrameTracker& tracker,
                                                  const std::vector<std::pair<int, Vec3d>>& joints) {
  const Actor& actor = tracker.actor();
  auto find = [&](CanonicalJoint c) -> std::optional<Vec3d> {
    const int j = actor.canonical_joints[static_cast<int>(c)];
    for (const auto& [joint, p] : joints) {
      if (joint == j) return p;
    }
    return std::nullopt;
  };
  const auto left_hip = find(CanonicalJoint::kLeftHip), right_hip = find(CanonicalJoint::kRightHip);
  std::optional<Vec3d> pelvis = find(CanonicalJoint::kPelvis);
  if (!pelvis && left_hip && right_hip) pelvis = 0.5 * (*left_hip + *right_hip);
  if (!pelvis || !left_hip || !right_hip) return std::nullopt;
  // Facing: the hips' left direction turned a quarter about +Y (left = +X at rest, forward = +Z).
  Vec3d left = *left_hip - *right_hip;
  const auto ls = find(CanonicalJoint::kLeftShoulder), rs = find(CanonicalJoint::kRightShoulder);
  if (ls && rs) left += *ls - *rs;
  left.y() = 0;
  if (left.norm() < 1e-6) return std::nullopt;
  const double yaw = std::atan2(-left.z(), left.x());
  const std::vector<Rigid3d> rest = RestWorldFromJoint(actor.skeleton);
  const int pelvis_joint = actor.canonical_joints[static_cast<int>(CanonicalJoint::kPelvis)];
  const Vec3d rest_pelvis = rest[pelvis_joint].translation();
  const Vec3d centroid = SurfaceCentroid(tracker);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Vec3d::UnitY()).toRotationMatrix();
  // The centroid that puts the rest pelvis onto the measured one.
  const Vec3d centre = *pelvis + r * (centroid - rest_pelvis);
  return RestPoseAt(tracker, centre, yaw);
}

std::vector<std::pair<int, Vec3d>> TriangulateKeypoints(const FrameObservation& observation,
                                                        const std::vector<Camera>& cameras,
                                                        double min_confidence) {
  std::map<int, std::vector<const PointTarget*>> by_joint;
  for (const PointTarget& k : observation.keypoints) {
    if (k.is_joint && k.weight >= min_confidence) by_joint[k.index].push_back(&k);
  }
  std::vector<std::pair<int, Vec3d>> joints;
  for (const auto& [joint, views] : by_joint) {
    if (views.size() < 2) continue;
    Eigen::MatrixXd a(2 * views.size(), 4);
    for (size_t i = 0; i < views.size(); ++i) {
      const Camera& camera = cameras[views[i]->camera];
      const Vec2d n = camera.Undistort(Vec2d((views[i]->pixel.x() - camera.cx) / camera.fx,
                                             (views[i]->pixel.y() - camera.cy) / camera.fy));
      Eigen::Matrix<double, 3, 4> p = camera.cam_from_world.matrix().topRows<3>();
      const double w = views[i]->weight;
      a.row(2 * i) = w * (n.x() * p.row(2) - p.row(0));
      a.row(2 * i + 1) = w * (n.y() * p.row(2) - p.row(1));
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
    const Eigen::Vector4d h = svd.matrixV().col(3);
    if (std::abs(h[3]) < 1e-12) continue;
    const Vec3d p = h.head<3>() / h[3];
    if (p.allFinite()) joints.emplace_back(joint, p);
  }
  return joints;
}

FrameFit GlobalSearch(const FrameTracker& tracker, const FrameObservation& observation,
                      const std::vector<std::vector<double>>& extra_starts, int outer_iterations) {
  std::vector<std::vector<double>> starts = extra_starts;
  // From the user's keypoints or markers.
  std::vector<std::pair<int, Vec3d>> joints;
  for (const MarkerTarget& m : observation.markers) joints.emplace_back(m.joint, m.position);
  if (joints.empty()) joints = TriangulateKeypoints(observation, tracker.cameras(), tracker.options().min_keypoint_confidence);
  if (auto x = RootFromJoints(tracker, joints)) starts.push_back(*x);
  // The rest pose at the visual-hull centre, turned to every orientation.
  if (const auto centre = VisualHullCentre(observation, tracker.cameras())) {
    const int n = tracker.options().search_orientations;
    for (int i = 0; i < n; ++i) starts.push_back(RestPoseAt(tracker, *centre, 2 * M_PI * i / n));
  }
  if (starts.empty()) throw InputError("tracking: no start (fewer than two cameras see the actor)");
  std::vector<FrameFit> coarse;
  for (const std::vector<double>& x0 : starts) {
    // Coarse to fine: place and turn the body, then the trunk and the limbs' roots, then all.
    FrameFit fit = tracker.Fit(observation, x0, nullptr, {}, outer_iterations, FitStage::kRoot);
    coarse.push_back(tracker.Fit(observation, fit.x, nullptr, {}, outer_iterations, FitStage::kTrunk));
  }
  // The best coarse fit, and the best facing the other way when it explains the masks almost as
  // well: with the limbs still at rest, front and back can fit a silhouette alike (a walk's legs
  // apart, a template that is not the filmed person's); the knees' and feet's limits tell them
  // apart once the limbs are fitted (docs/results.md, the cross-actor walk).
  const FrameFit* best_coarse = &*std::max_element(
      coarse.begin(), coarse.end(), [](const FrameFit& a, const FrameFit& b) { return a.mean_iou < b.mean_iou; });
  std::vector<const FrameFit*> finalists = {best_coarse};
  const Vec3d facing = Facing(tracker, best_coarse->pose);
  const FrameFit* opposite = nullptr;
  for (const FrameFit& fit : coarse) {
    if (Facing(tracker, fit.pose).dot(facing) >= 0) continue;
    if (!opposite || fit.mean_iou > opposite->mean_iou) opposite = &fit;
  }
  if (opposite) {
    VBC_LOG_DEBUG("global search: best coarse IoU {:.4f}, facing the other way {:.4f}", best_coarse->mean_iou,
                  opposite->mean_iou);
    if (opposite->mean_iou >= best_coarse->mean_iou - kFacingAmbiguityIou) finalists.push_back(opposite);
  }
  // Each finalist's limbs searched and everything fitted (a fit of the limbs from rest, without
  // the search, did not tell front from back); the better by IoU, its limbs searched and fitted
  // again.
  FrameFit best;
  best.mean_iou = -1;
  for (const FrameFit* finalist : finalists) {
    FrameFit fit = tracker.Fit(observation, SearchLimbs(tracker, observation, finalist->x), nullptr, {},
                               outer_iterations, FitStage::kAll);
    VBC_LOG_DEBUG("global search: finalist with coarse IoU {:.4f}: {:.4f} with its limbs", finalist->mean_iou,
                  fit.mean_iou);
    if (fit.mean_iou > best.mean_iou) best = std::move(fit);
  }
  best = tracker.Fit(observation, SearchLimbs(tracker, observation, best.x), nullptr, {}, outer_iterations, FitStage::kAll);
  return best;
}

}  // namespace vbc
