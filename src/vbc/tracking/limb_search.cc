#include "vbc/tracking/limb_search.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include <Eigen/Dense>

namespace vbc {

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

namespace {

using C = CanonicalJoint;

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

// What the search judges by, and the best it has found so far.
struct Search {
  const FrameTracker& tracker;
  const FrameObservation& observation;
  std::vector<double> x;
  double best_iou = 0;

  double Iou(const std::vector<double>& candidate) const {
    double mean = 0;
    tracker.SilhouetteIou(observation, PoseFromParameters(tracker.parameterization(), candidate.data(), tracker.base()), &mean);
    return mean;
  }
  // Keeps `candidate` when it fits better; returns its IoU.
  double Offer(const std::vector<double>& candidate) {
    const double iou = Iou(candidate);
    if (iou > best_iou) {
      best_iou = iou;
      x = candidate;
    }
    return iou;
  }
};

// A limb's joints as parameter blocks and offsets.
struct Limb {
  C root_joint, mid_joint;
  bool leg = false;
  int root = -1, mid = -1;
  int end = -1;        // an arm's wrist (candidates start with it at rest); -1 for legs
  int clavicle = -1;   // an arm's clavicle block, -1 without one
};

std::vector<Limb> LimbsOf(const FrameTracker& tracker) {
  const Actor& actor = tracker.actor();
  const PoseParameterization& param = tracker.parameterization();
  const std::tuple<C, C, C> chains[] = {{C::kLeftShoulder, C::kLeftElbow, C::kLeftWrist},
                                        {C::kRightShoulder, C::kRightElbow, C::kRightWrist},
                                        {C::kLeftHip, C::kLeftKnee, C::kLeftAnkle},
                                        {C::kRightHip, C::kRightKnee, C::kRightAnkle}};
  std::vector<Limb> limbs;
  for (const auto& [root_joint, mid_joint, end_joint] : chains) {
    Limb limb{root_joint, mid_joint};
    limb.root = param.block_of_joint[actor.canonical_joints[static_cast<int>(root_joint)]];
    limb.mid = param.block_of_joint[actor.canonical_joints[static_cast<int>(mid_joint)]];
    if (limb.root < 0 || limb.mid < 0) continue;
    limb.leg = root_joint == C::kLeftHip || root_joint == C::kRightHip;
    if (!limb.leg) {
      // A hand's rotation fitted to a wrong forearm turns the hand to where the forearm should
      // be; with the forearm moved it is meaningless.
      limb.end = param.block_of_joint[actor.canonical_joints[static_cast<int>(end_joint)]];
      // The clavicle (the shoulder's parent) raises and lowers the shoulder.
      const int clavicle_joint = actor.skeleton.parents[actor.canonical_joints[static_cast<int>(root_joint)]];
      const int block = clavicle_joint >= 0 ? param.block_of_joint[clavicle_joint] : -1;
      if (block >= 0 && param.limit_names[block] == "clavicle") limb.clavicle = block;
    }
    limbs.push_back(limb);
  }
  return limbs;
}

// Middle-joint flexions to try (NaN: keep the current one): the knee bends back, the elbow
// either way.
std::vector<double> BendsOf(const Limb& limb) {
  const double keep = std::numeric_limits<double>::quiet_NaN();
  return limb.leg ? std::vector<double>{keep, 0.0, 0.7, 1.4} : std::vector<double>{keep, -0.3, 0.4, 1.1, 1.8, 2.4};
}

// An arm candidate with its IoU before fitting and the index of its bend.
struct Candidate {
  double iou;
  size_t bend;
  std::vector<double> x;
};

// Swings forward and back (about X) and out (about Z) of the limb's root, from where the limb is
// and from the rest pose (a limb far off is not found from where it is), each with every bend.
std::vector<Candidate> TrySwingsAndBends(const Limb& limb, const std::vector<double>& neutral, Search* search) {
  const PoseParameterization& param = search->tracker.parameterization();
  const int ro = PoseParameterization::RotationOffset(limb.root), mo = PoseParameterization::RotationOffset(limb.mid);
  const std::vector<Vec3d> swings = {Vec3d::Zero(), Vec3d(0.6, 0, 0), Vec3d(-0.6, 0, 0), Vec3d(1.2, 0, 0),
                                     Vec3d(-1.2, 0, 0), Vec3d(0, 0, 0.5), Vec3d(0, 0, -0.5)};
  const std::vector<double> bends = BendsOf(limb);
  const std::vector<double> start = search->x;
  std::vector<Candidate> scored = {{search->best_iou, 0, start}};
  for (int from_rest = 0; from_rest < 2; ++from_rest) {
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
        if (limb.end >= 0) {
          for (int i = 0; i < 3; ++i) candidate[PoseParameterization::RotationOffset(limb.end) + i] = 0;
        }
        ClampToLimits(param, &candidate);
        const double iou = search->Offer(candidate);
        if (!limb.leg) scored.push_back({iou, b, candidate});
      }
    }
  }
  return scored;
}

bool ByIou(const Candidate& a, const Candidate& b) { return a.iou > b.iou; }

// The best candidates twisted about the upper arm's own axis too: the twist keeps the elbow where
// it is and turns the forearm's plane, which the swings do not reach. Leaves `scored` sorted.
void AddUpperArmTwists(const Limb& limb, const Search& search, std::vector<Candidate>* scored) {
  const Actor& actor = search.tracker.actor();
  const PoseParameterization& param = search.tracker.parameterization();
  const int ro = PoseParameterization::RotationOffset(limb.root);
  std::sort(scored->begin(), scored->end(), ByIou);
  const int mid_joint = actor.canonical_joints[static_cast<int>(limb.mid_joint)];
  const int root_joint = actor.canonical_joints[static_cast<int>(limb.root_joint)];
  const std::vector<Rigid3d> rest = RestWorldFromJoint(actor.skeleton);
  const Vec3d bone = param.frames[limb.root].transpose() *
                     (rest[mid_joint].translation() - rest[root_joint].translation()).normalized();
  const size_t twisted = std::min<size_t>(5, scored->size());
  for (size_t i = 0; i < twisted; ++i) {
    for (double twist : {-1.2, -0.6, 0.6, 1.2}) {
      std::vector<double> candidate = (*scored)[i].x;
      SetVector(RotationOfVector(&candidate[ro]) * Eigen::AngleAxisd(twist, bone).toRotationMatrix(), &candidate[ro]);
      ClampToLimits(param, &candidate);
      scored->push_back({search.Iou(candidate), (*scored)[i].bend, candidate});
    }
  }
  std::sort(scored->begin(), scored->end(), ByIou);
}

// An arm's best `refine` candidates of each bend fitted briefly, the best fit kept: the IoU of a
// candidate before its fit says little about where its fit ends (a folded elbow scores well), and
// across bends least of all. `scored` sorted best first.
void KeepBestFittedPerBend(const std::vector<Candidate>& scored, size_t num_bends, int refine, Search* search) {
  std::vector<int> fitted_of_bend(num_bends, 0);
  double best_fitted = -1;
  for (const Candidate& c : scored) {
    if (fitted_of_bend[c.bend]++ >= refine) continue;
    const FrameFit fit = search->tracker.Fit(search->observation, c.x, nullptr, {}, 1, FitStage::kAll);
    if (fit.mean_iou > best_fitted) {
      best_fitted = fit.mean_iou;
      search->x = fit.x;
    }
  }
  search->best_iou = search->Iou(search->x);
}

// The clavicle raised and lowered, with the upper arm turned back so that the arm keeps its
// direction.
void SearchClavicle(const Limb& limb, Search* search) {
  const PoseParameterization& param = search->tracker.parameterization();
  const int co = PoseParameterization::RotationOffset(limb.clavicle), ro = PoseParameterization::RotationOffset(limb.root);
  const std::vector<double> before = search->x;
  const Eigen::Matrix3d arm = RotationOfVector(&before[co]) * RotationOfVector(&before[ro]);
  for (double dz : {-1.0, -0.75, -0.5, -0.25, 0.25, 0.5, 0.75, 1.0}) {
    std::vector<double> candidate = before;
    candidate[co + 2] += dz;
    ClampToLimits(param, &candidate);
    SetVector(RotationOfVector(&candidate[co]).transpose() * arm, &candidate[ro]);
    ClampToLimits(param, &candidate);
    search->Offer(candidate);
  }
}

}  // namespace

std::vector<double> SearchLimbs(const FrameTracker& tracker, const FrameObservation& observation,
                                std::vector<double> x) {
  Search search{tracker, observation, std::move(x)};
  search.best_iou = search.Iou(search.x);
  std::vector<double> neutral(search.x.size(), 0.0);
  SetArmsHanging(tracker, &neutral);
  const int refine = tracker.options().limb_refine_candidates;
  for (const Limb& limb : LimbsOf(tracker)) {
    std::vector<Candidate> scored = TrySwingsAndBends(limb, neutral, &search);
    if (!limb.leg && refine > 0) {
      AddUpperArmTwists(limb, search, &scored);
      KeepBestFittedPerBend(scored, BendsOf(limb).size(), refine, &search);
    }
    if (limb.clavicle >= 0) SearchClavicle(limb, &search);
  }
  return search.x;
}

}  // namespace vbc
