// Synthetic databases for the database tests: a small rig and seeded frames with known contents.
#pragma once

#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "vbc/database/catalog.h"
#include "vbc/util/sha256.h"
#include "vbc/util/test_paths.h"

namespace vbc::testing {

inline std::filesystem::path FreshDatabaseDir(const std::string& name) {
  const std::filesystem::path dir = TempDir(name);
  std::filesystem::remove_all(dir);
  return dir;
}

// The database's actor file as a capture leaves it: bytes standing for the .glb, and their digest
// recorded (db verify checks the file's presence and digest, not its contents).
inline void AttachTestActor(Database* db) {
  const std::string bytes = "the test actor";
  std::ofstream(db->folder() / kDatabaseActorFileName, std::ios::binary) << bytes;
  db->RecordActorDigest(Sha256Hex(bytes));
}

// Three cameras around the origin; the last has an odd size (exercises the mp4 padding).
inline std::vector<Camera> TestCameras() {
  return {LookAtCamera("c0", Vec3d(0, 1.5, 3), Vec3d(0, 1, 0), Vec3d(0, 1, 0), 45, 64, 48),
          LookAtCamera("c1", Vec3d(3, 1.5, 0), Vec3d(0, 1, 0), Vec3d(0, 1, 0), 45, 64, 48),
          LookAtCamera("c2", Vec3d(-2, 2.0, -2), Vec3d(0, 1, 0), Vec3d(0, 1, 0), 50, 64, 48)};
}

inline DatabaseCreateOptions TestOptions(bool tracked = true, int num_facets = 100,
                                         ImageFormat format = ImageFormat::kPng) {
  DatabaseCreateOptions options;
  options.cameras = TestCameras();
  options.actor_name = "test_actor";
  if (tracked) {
    for (int j = 0; j < 20; ++j) options.skeleton_joint_names.push_back("joint" + std::to_string(j));
  }
  options.tracked = tracked;
  options.num_facets = num_facets;
  options.images.format = format;
  options.provenance = {{"command", "database_test"}, {"seed", 1}};
  return options;
}

inline SequenceInfo TestSequence(const std::string& name, int num_frames = 6) {
  SequenceInfo info;
  info.name = name;
  info.motion_source = "builtin:" + name;
  info.direction_deg = 90;
  info.num_frames = num_frames;
  info.fps = 30;
  info.provenance = {{"motion", name}};
  return info;
}

// Frame `frame` of a sequence, fully determined by (seed, frame): images, masks, poses, bits.
inline FrameInput TestFrame(const DatabaseCreateOptions& options, int seed, int frame) {
  std::mt19937 rng(seed * 1000 + frame);
  std::uniform_real_distribution<float> u(-1, 1);
  cv::RNG pixels(seed * 1000 + frame);
  auto random_pose = [&] {
    FramePose pose;
    for (Vec3f& p : pose.joints_in_world) p = Vec3f(u(rng), u(rng) + 1, u(rng));
    pose.pose.root_translation = Vec3d(u(rng), u(rng), u(rng));
    for (size_t j = 0; j < options.skeleton_joint_names.size(); ++j)
      pose.pose.rotations.push_back(Quatd(u(rng), u(rng), u(rng), u(rng) + 2).normalized());
    return pose;
  };
  FrameInput input;
  input.frame = frame;
  if (options.tracked) {
    input.tracked = random_pose();
    input.truth = random_pose();
  }
  for (const Camera& camera : options.cameras) {
    FrameViewInput view;
    view.image = cv::Mat(camera.height, camera.width, CV_8UC3);
    pixels.fill(view.image, cv::RNG::UNIFORM, 0, 256);
    view.mask = cv::Mat(camera.height, camera.width, CV_8UC1, cv::Scalar(0));
    cv::circle(view.mask, {camera.width / 2, camera.height / 2}, 5 + frame % 10, 255, -1);
    if (options.tracked) {
      RegisteredFrame registered;
      for (Vec3f& p : registered.joints) p = Vec3f(u(rng), u(rng), u(rng));
      registered.camera_center = Vec3f(u(rng), u(rng), u(rng)) * 3;
      view.registered = registered;
    }
    view.visible_facets = FacetBitset(options.num_facets);
    for (int f = 0; f < options.num_facets; ++f)
      if (rng() % 3 == 0) view.visible_facets.Set(f);
    input.views.push_back(std::move(view));
  }
  return input;
}

}  // namespace vbc::testing
