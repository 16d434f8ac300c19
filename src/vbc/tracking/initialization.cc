#include "vbc/tracking/initialization.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include <Eigen/Dense>

#include "vbc/util/exception.h"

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
// The rest surface's centroid over evenly spaced samples (as a mask's centroid weighs the body;
// the mesh's own vertices crowd in the face and hands).
Vec3d SurfaceCentroid(const FrameTracker& tracker) {
  Vec3d c = Vec3d::Zero();
  for (int v : tracker.sample_vertices()) c += tracker.actor().mesh.positions[v].cast<double>();
  return c / std::max<size_t>(1, tracker.sample_vertices().size());
}
}  // namespace

void SetArmsHanging(const FrameTracker& tracker, std::vector<double>* x) {
  const Actor& actor = tracker.actor();
  const PoseParameterization& param = tracker.parameterization();
  const std::vector<Rigid3d> rest = RestWorldFromJoint(actor.skeleton);
  using C = CanonicalJoint;
  for (const auto& [shoulder, elbow, side] : {std::tuple{C::kLeftShoulder, C::kLeftElbow, 1.0}, std::tuple{C::kRightShoulder, C::kRightElbow, -1.0}}) {
    const int s = actor.canonical_joints[static_cast<int>(shoulder)], e = actor.canonical_joints[static_cast<int>(elbow)];
    const int k = param.block_of_joint[s];
    if (k < 0) continue;
    const Vec3d d = (rest[e].translation() - rest[s].translation()).normalized();
    const Vec3d down = Vec3d(0.15 * side, -1, 0).normalized();
    const Eigen::AngleAxisd turn(Quatd::FromTwoVectors(d, down));
    // At rest the rest-aligned frame is the world's: w turns the arm in world axes.
    const Vec3d w = param.frames[k].transpose() * (turn.axis() * turn.angle());
    for (int i = 0; i < 3; ++i) (*x)[PoseParameterization::RotationOffset(k) + i] = w[i];
  }
}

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

namespace {

Eigen::Matrix3d RotationOfVector(const double* w) {
  const Vec3d v(w[0], w[1], w[2]);
  const double angle = v.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, v / angle).toRotationMatrix();
}

void SetVector(const Eigen::Matrix3d& r, double* w) {
  const Eigen::AngleAxisd aa(r);
  const Vec3d v = aa.axis() * aa.angle();
  for (int i = 0; i < 3; ++i) w[i] = v[i];
}

}  // namespace

std::vector<double> SearchLimbs(const FrameTracker& tracker, const FrameObservation& observation,
                                std::vector<double> x) {
  const Actor& actor = tracker.actor();
  const PoseParameterization& param = tracker.parameterization();
  using C = CanonicalJoint;
  const std::tuple<C, C, C> limbs[] = {{C::kLeftShoulder, C::kLeftElbow, C::kLeftWrist},
                                       {C::kRightShoulder, C::kRightElbow, C::kRightWrist},
                                       {C::kLeftHip, C::kLeftKnee, C::kLeftAnkle},
                                       {C::kRightHip, C::kRightKnee, C::kRightAnkle}};
  auto iou_of = [&](const std::vector<double>& candidate) {
    double mean = 0;
    tracker.SilhouetteIou(observation, PoseFromParameters(param, candidate.data(), tracker.base()), &mean);
    return mean;
  };
  double best_iou = iou_of(x);
  std::vector<double> neutral(x.size(), 0.0);
  SetArmsHanging(tracker, &neutral);
  for (const auto& [root_joint, mid_joint, end_joint] : limbs) {
    const int root = param.block_of_joint[actor.canonical_joints[static_cast<int>(root_joint)]];
    const int mid = param.block_of_joint[actor.canonical_joints[static_cast<int>(mid_joint)]];
    if (root < 0 || mid < 0) continue;
    const bool leg = root_joint == C::kLeftHip || root_joint == C::kRightHip;
    const int ro = PoseParameterization::RotationOffset(root), mo = PoseParameterization::RotationOffset(mid);
    // A hand's rotation fitted to a wrong forearm turns the hand to where the forearm should be;
    // with the forearm moved it is meaningless, so arm candidates start with the wrist at rest.
    const int end = leg ? -1 : param.block_of_joint[actor.canonical_joints[static_cast<int>(end_joint)]];
    // Swing forward and back (about X) and out (about Z); bend the knee back, the elbow either way.
    const std::vector<Vec3d> swings = {Vec3d::Zero(), Vec3d(0.6, 0, 0), Vec3d(-0.6, 0, 0), Vec3d(1.2, 0, 0),
                                       Vec3d(-1.2, 0, 0), Vec3d(0, 0, 0.5), Vec3d(0, 0, -0.5)};
    // Middle-joint flexions to try (NaN: keep the current one).
    const double keep = std::numeric_limits<double>::quiet_NaN();
    const std::vector<double> bends = leg ? std::vector<double>{keep, 0.0, 0.7, 1.4} : std::vector<double>{keep, -0.3, 0.4, 1.1, 1.8, 2.4};
    // The clavicle (the shoulder's parent) raises and lowers the shoulder; turned with the upper
    // arm turned back, so the arm keeps its direction.
    const int clavicle_joint = actor.skeleton.parents[actor.canonical_joints[static_cast<int>(root_joint)]];
    const int clavicle = !leg && clavicle_joint >= 0 ? param.block_of_joint[clavicle_joint] : -1;
    const bool has_clavicle = clavicle >= 0 && param.limit_names[clavicle] == "clavicle";
    const int clavicle_offset = has_clavicle ? PoseParameterization::RotationOffset(clavicle) : -1;
    const std::vector<double> start = x;
    // Arm candidates by silhouette IoU, each with the index of its bend.
    struct Candidate {
      double iou;
      size_t bend;
      std::vector<double> x;
    };
    std::vector<Candidate> scored = {{best_iou, 0, x}};
    // Swings from where the limb is and from the rest pose (a limb far off is not found from
    // where it is).
    for (int from_rest = 0; from_rest < 2; ++from_rest)
    for (const Vec3d& swing : swings) {
      for (size_t b = 0; b < bends.size(); ++b) {
        const double bend = bends[b];
        if (!from_rest && swing.isZero() && std::isnan(bend)) continue;
        std::vector<double> candidate = start;
        for (int i = 0; i < 3; ++i) candidate[ro + i] = (from_rest ? neutral[ro + i] : start[ro + i]) + swing[i];
        if (!std::isnan(bend)) {
          candidate[mo] = bend;
          candidate[mo + 1] = candidate[mo + 2] = 0;
        }
        if (end >= 0) {
          for (int i = 0; i < 3; ++i) candidate[PoseParameterization::RotationOffset(end) + i] = 0;
        }
        ClampToLimits(param, &candidate);
        const double iou = iou_of(candidate);
        if (!leg) scored.push_back({iou, b, candidate});
        if (iou > best_iou) {
          best_iou = iou;
          x = candidate;
        }
      }
    }
    // An arm's best candidates of each bend fitted briefly: the IoU of a candidate before its
    // fit says little about where its fit ends (a folded elbow scores well), and across bends
    // least of all.
    const int refine = tracker.options().limb_refine_candidates;
    if (!leg && refine > 0) {
      auto by_iou = [](const Candidate& a, const Candidate& b) { return a.iou > b.iou; };
      std::sort(scored.begin(), scored.end(), by_iou);
      // The best candidates twisted about the upper arm's own axis too: the twist keeps the
      // elbow where it is and turns the forearm's plane, which the swings do not reach.
      const int mid_joint_index = actor.canonical_joints[static_cast<int>(mid_joint)];
      const int root_joint_index = actor.canonical_joints[static_cast<int>(root_joint)];
      const std::vector<Rigid3d> rest = RestWorldFromJoint(actor.skeleton);
      const Vec3d bone = param.frames[root].transpose() *
                         (rest[mid_joint_index].translation() - rest[root_joint_index].translation()).normalized();
      const size_t twisted = std::min<size_t>(5, scored.size());
      for (size_t i = 0; i < twisted; ++i) {
        for (double twist : {-1.2, -0.6, 0.6, 1.2}) {
          std::vector<double> candidate = scored[i].x;
          SetVector(RotationOfVector(&candidate[ro]) * Eigen::AngleAxisd(twist, bone).toRotationMatrix(), &candidate[ro]);
          ClampToLimits(param, &candidate);
          scored.push_back({iou_of(candidate), scored[i].bend, candidate});
        }
      }
      std::sort(scored.begin(), scored.end(), by_iou);
      std::vector<int> fitted_of_bend(bends.size(), 0);
      double best_fitted = -1;
      for (const Candidate& c : scored) {
        if (fitted_of_bend[c.bend]++ >= refine) continue;
        const FrameFit fit = tracker.Fit(observation, c.x, nullptr, {}, 1, FitStage::kAll);
        if (fit.mean_iou > best_fitted) {
          best_fitted = fit.mean_iou;
          x = fit.x;
        }
      }
      best_iou = iou_of(x);
    }
    if (has_clavicle) {
      const int co = clavicle_offset;
      const std::vector<double> before = x;
      const Eigen::Matrix3d arm = RotationOfVector(&before[co]) * RotationOfVector(&before[ro]);
      for (double dz : {-1.0, -0.75, -0.5, -0.25, 0.25, 0.5, 0.75, 1.0}) {
        std::vector<double> candidate = before;
        candidate[co + 2] += dz;
        ClampToLimits(param, &candidate);
        SetVector(RotationOfVector(&candidate[co]).transpose() * arm, &candidate[ro]);
        ClampToLimits(param, &candidate);
        const double iou = iou_of(candidate);
        if (iou > best_iou) {
          best_iou = iou;
          x = candidate;
        }
      }
    }
  }
  return x;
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
  FrameFit best;
  best.mean_iou = -1;
  for (const std::vector<double>& x0 : starts) {
    // Coarse to fine: place and turn the body, then the trunk and the limbs' roots, then all.
    FrameFit fit = tracker.Fit(observation, x0, nullptr, {}, outer_iterations, FitStage::kRoot);
    fit = tracker.Fit(observation, fit.x, nullptr, {}, outer_iterations, FitStage::kTrunk);
    if (fit.mean_iou > best.mean_iou) best = std::move(fit);
  }
  // The limbs of the best start, then all joints.
  best = tracker.Fit(observation, SearchLimbs(tracker, observation, best.x), nullptr, {}, outer_iterations, FitStage::kAll);
  best = tracker.Fit(observation, SearchLimbs(tracker, observation, best.x), nullptr, {}, outer_iterations, FitStage::kAll);
  return best;
}

}  // namespace vbc
