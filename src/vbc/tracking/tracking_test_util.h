// Test fixtures of the tracking stage: a ring of cameras, masks rendered by the rasterizer from a
// known pose, and the built-in motions on the actor (the sample actor and its fixture:
// actor/sample_actor_test_fixture.h).
#pragma once

#include <gtest/gtest.h>

#include <vector>

#include <opencv2/core.hpp>

#include "vbc/actor/sample_actor.h"
#include "vbc/actor/sample_actor_test_fixture.h"
#include "vbc/motion/basic_motions.h"
#include "vbc/motion/retarget.h"
#include "vbc/raster/rasterizer.h"
#include "vbc/tracking/frame_tracker.h"

namespace vbc::testing {

// `n` cameras on a ring of radius 3.5 m at 1.3 m height, looking at the studio centre.
inline std::vector<Camera> RingCameras(int n, int width, int height) {
  std::vector<Camera> cameras;
  for (int c = 0; c < n; ++c) {
    const double a = 2 * M_PI * c / n + 0.3;
    cameras.push_back(LookAtCamera("c" + std::to_string(c), Vec3d(3.5 * std::sin(a), 1.3 + 0.3 * (c % 2), 3.5 * std::cos(a)),
                                   Vec3d(0, 0.9, 0), Vec3d::UnitY(), 50, width, height));
  }
  return cameras;
}

// The actor's mask in every camera for `pose` (the rasterizer's coverage, 2x2 supersampled).
inline std::vector<cv::Mat> RenderMasks(const Actor& actor, const std::vector<Camera>& cameras, const Pose& pose) {
  std::vector<Vec3f> positions;
  SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, pose), &positions, nullptr);
  std::vector<cv::Mat> masks;
  for (const Camera& camera : cameras) {
    RasterOptions options;
    options.supersample = 2;
    options.compute_labels = false;
    RasterBuffers buffers;
    Rasterize(options, camera, positions, actor.mesh.faces, {}, &buffers);
    cv::Mat mask(camera.height, camera.width, CV_8UC1);
    std::copy(buffers.coverage.begin(), buffers.coverage.end(), mask.data);
    masks.push_back(mask);
  }
  return masks;
}

inline FrameObservation ObservationOf(const std::vector<cv::Mat>& masks, int contour_stride) {
  FrameObservation o;
  for (const cv::Mat& m : masks) o.masks.push_back(MakeMaskField(m, contour_stride));
  o.gray.resize(masks.size());
  return o;
}

// A built-in motion on the actor, at 30 fps, performed in place over the studio's centre (as
// `vbc studio capture` films it).
inline Motion BuiltinOnActor(const Actor& actor, const std::string& name) {
  BasicMotionOptions options;
  options.fps = 30;
  Motion motion = RetargetMotion(RetargetOptions{}, MakeBasicMotion(name, options), actor);
  const int n = motion.num_frames();
  const Vec3d first = motion.frames.front().root_translation, last = motion.frames.back().root_translation;
  for (int f = 0; f < n; ++f) {
    const Vec3d drift = n > 1 ? Vec3d(first + (last - first) * f / (n - 1.0)) : first;
    motion.frames[f].root_translation.x() -= drift.x();
    motion.frames[f].root_translation.z() -= drift.z();
  }
  return motion;
}

inline double MeanJointErrorCm(const Actor& actor, const Pose& a, const Pose& b, double* max_cm = nullptr) {
  const std::vector<Rigid3d> wa = ForwardKinematics(actor.skeleton, a), wb = ForwardKinematics(actor.skeleton, b);
  double sum = 0, worst = 0;
  for (int c = 0; c < kNumCanonicalJoints; ++c) {
    const int j = actor.canonical_joints[c];
    const double e = 100 * (wa[j].translation() - wb[j].translation()).norm();
    sum += e;
    worst = std::max(worst, e);
  }
  if (max_cm) *max_cm = worst;
  return sum / kNumCanonicalJoints;
}

}  // namespace vbc::testing
