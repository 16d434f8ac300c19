#include "vbc/pipeline/tracking_noise.h"

#include <cmath>
#include <random>

#include "vbc/util/exception.h"

namespace vbc {

void TrackingNoiseOptions::Check() const {
  if (!(mean_joint_error_m >= 0) || !std::isfinite(mean_joint_error_m))
    VBC_THROW_INPUT("tracking noise: mean_joint_error_m = {} must be >= 0", mean_joint_error_m);
  if (!(max_frequency_hz > 0)) VBC_THROW_INPUT("tracking noise: max_frequency_hz = {} must be > 0", max_frequency_hz);
  if (!(root_share >= 0 && root_share <= 1)) VBC_THROW_INPUT("tracking noise: root_share = {} must be in [0, 1]", root_share);
}

namespace {

// A smooth zero-mean signal: three sinusoids with seeded frequencies in (0.2, 1] * max and phases.
struct SmoothSignal {
  double freq[3], phase[3], weight[3];
  double At(double t) const {
    double v = 0;
    for (int k = 0; k < 3; ++k) v += weight[k] * std::sin(2 * M_PI * freq[k] * t + phase[k]);
    return v;
  }
};

SmoothSignal MakeSignal(std::mt19937_64* rng, double max_hz) {
  std::uniform_real_distribution<double> u(0, 1);
  SmoothSignal s;
  for (int k = 0; k < 3; ++k) {
    s.freq[k] = max_hz * (0.2 + 0.8 * u(*rng));
    s.phase[k] = 2 * M_PI * u(*rng);
    s.weight[k] = 0.5 + u(*rng);
  }
  return s;
}

Motion Perturb(const Motion& motion, const std::vector<std::array<SmoothSignal, 3>>& rot,
               const std::array<SmoothSignal, 3>& root, double rot_amplitude_rad, double root_amplitude_m) {
  Motion out = motion;
  for (int f = 0; f < motion.num_frames(); ++f) {
    const double t = f / motion.fps;
    Pose& pose = out.frames[f];
    for (size_t j = 0; j < pose.rotations.size(); ++j) {
      const Vec3d w(rot[j][0].At(t), rot[j][1].At(t), rot[j][2].At(t));
      const Vec3d aa = rot_amplitude_rad * w;
      const double angle = aa.norm();
      if (angle > 0) pose.rotations[j] = (pose.rotations[j] * Quatd(Eigen::AngleAxisd(angle, aa / angle))).normalized();
    }
    pose.root_translation += root_amplitude_m * Vec3d(root[0].At(t), root[1].At(t), root[2].At(t));
  }
  return out;
}

}  // namespace

double MeanCanonicalJointError(const Actor& actor, const Motion& a, const Motion& b) {
  VBC_CHECK_EQ(a.num_frames(), b.num_frames());
  if (a.num_frames() == 0) return 0;
  double sum = 0;
  for (int f = 0; f < a.num_frames(); ++f) {
    const std::vector<Rigid3d> wa = ForwardKinematics(actor.skeleton, a.frames[f]);
    const std::vector<Rigid3d> wb = ForwardKinematics(actor.skeleton, b.frames[f]);
    for (int c = 0; c < kNumCanonicalJoints; ++c) {
      const int j = actor.canonical_joints[c];
      sum += (wa[j].translation() - wb[j].translation()).norm();
    }
  }
  return sum / (a.num_frames() * kNumCanonicalJoints);
}

Motion AddTrackingNoise(const TrackingNoiseOptions& options, const Actor& actor, const Motion& motion,
                        uint64_t sequence_key) {
  options.Check();
  if (options.mean_joint_error_m == 0 || motion.num_frames() == 0) return motion;
  std::mt19937_64 rng(options.seed * 0x9E3779B97F4A7C15ull + sequence_key);
  std::vector<std::array<SmoothSignal, 3>> rot(actor.skeleton.num_joints());
  for (auto& r : rot)
    for (auto& s : r) s = MakeSignal(&rng, options.max_frequency_hz);
  std::array<SmoothSignal, 3> root;
  for (auto& s : root) s = MakeSignal(&rng, options.max_frequency_hz);

  // Calibrate: the error is close to linear in the amplitude for small errors; a few secant steps
  // hit the target to well under 1%.
  const double target = options.mean_joint_error_m;
  const double root_m = options.root_share * target;
  double rot_rad = 0.02;
  for (int it = 0; it < 8; ++it) {
    const double e = MeanCanonicalJointError(actor, motion, Perturb(motion, rot, root, rot_rad, root_m));
    if (e <= 0) break;
    rot_rad *= target / e;
  }
  return Perturb(motion, rot, root, rot_rad, root_m);
}

}  // namespace vbc
