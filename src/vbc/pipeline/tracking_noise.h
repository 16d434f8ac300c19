// Imperfect tracking for the virtual studio (DESIGN.md §6): the database stores the true pose
// plus small, smooth, seeded errors, as model-based performance capture would give.
//
// Each joint's rotation gets a smooth random rotation (a sum of a few low-frequency sinusoids per
// axis with seeded frequencies and phases) and the root a smooth random offset. The amplitude is
// calibrated per sequence so that the mean error of the 16 canonical joint positions over the
// sequence equals `mean_joint_error_m` (0 = exact poses).
#pragma once

#include <cstdint>

#include "vbc/body/actor.h"
#include "vbc/motion/motion.h"

namespace vbc {

struct TrackingNoiseOptions {
  // Target mean canonical-joint position error over a sequence, metres; >= 0 (0 = no noise).
  double mean_joint_error_m = 0.01;
  // Highest frequency of the error, Hz; > 0. Real trackers err smoothly (a few Hz at most).
  double max_frequency_hz = 1.5;
  // Share of the error carried by the root translation, [0, 1].
  double root_share = 0.3;
  uint64_t seed = 1;
  void Check() const;
};

// The tracked version of `motion` (on the actor's skeleton). `sequence_key` decorrelates
// sequences. Deterministic for the same inputs.
Motion AddTrackingNoise(const TrackingNoiseOptions& options, const Actor& actor, const Motion& motion,
                        uint64_t sequence_key);

// Mean over frames and the 16 canonical joints of |p_a - p_b| (metres).
double MeanCanonicalJointError(const Actor& actor, const Motion& a, const Motion& b);

}  // namespace vbc
