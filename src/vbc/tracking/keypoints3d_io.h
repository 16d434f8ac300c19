// Reader of EasyMocap's triangulated 3D keypoints (`keypoints3d/`), a tracking input like TRC
// markers: per frame, the people's body keypoints in the calibration's world.
//
// Layout: a folder of one JSON file per frame, the frame index the last run of digits in the
// file name (EasyMocap: keypoints3d/000000.json ...). Each file:
//   [{"id": 0, "keypoints3d": [[x, y, z, c], ... one per keypoint]}, ...]
// metres, the calibration's world axes, c the confidence in [0, 1] (0 = missing). The model is
// told by the point count: 25 = BODY_25 (EasyMocap's default body25), 18 = COCO.
// Errors (InputError naming the file, and the person): malformed JSON, a point that is not 3 or 4
// numbers, a point count no model has or that changes between files, non-finite values, a file
// name without a frame number, two files of one frame, a folder without files.
#pragma once

#include <filesystem>
#include <map>
#include <vector>

#include "vbc/body/body_parts.h"
#include "vbc/geometry/types.h"
#include "vbc/tracking/keypoints_io.h"

namespace vbc {

struct Person3d {
  int id = 0;
  std::vector<Vec3d> points;      // metres, the file's world
  std::vector<double> confidence; // per point, [0, 1]
};

struct Keypoints3dFrames {
  KeypointModel model = KeypointModel::kBody25;
  std::map<int, std::vector<Person3d>> frames;  // frame index -> people
};

Keypoints3dFrames ReadKeypoints3dFolder(const std::filesystem::path& folder);

// The person's canonical joints (the map's keypoints averaged, each at least `min_confidence`);
// NaN where a keypoint is missing or the joint has none.
std::array<Vec3d, kNumCanonicalJoints> CanonicalJointsOfPerson3d(const Person3d& person,
                                                                 const std::vector<KeypointJoint>& map,
                                                                 double min_confidence);

}  // namespace vbc
