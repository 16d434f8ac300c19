// Reader of OpenPose-style 2D keypoint JSON (OpenPose, and Pose2Sim's demos), and the mapping of
// its keypoint models onto vbc's 16 canonical joints (body/body_parts.h).
//
// Layout of a keypoint folder DIR: one subfolder per camera, each holding one JSON file per frame:
//   DIR/cam01_json/cam01.0000.json ...                        (Pose2Sim demos)
//   DIR/cam01/cam01_000000000012_keypoints.json ...           (OpenPose's own naming)
// A subfolder belongs to the calibration camera whose name it equals, or starts with followed by a
// character that is not a letter or digit (cam01_json -> cam01; the longest such camera name wins).
// Frame index = the last run of digits in the file name before ".json" / "_keypoints.json".
// Each file: {"people": [{"pose_keypoints_2d": [x0, y0, c0, x1, y1, c1, ...]}, ...]}.
//
// Conventions: x, y are pixels with (0, 0) the centre of the top-left pixel (OpenPose's and vbc's
// convention, camera/camera.h); c is the detector's confidence, in [0, 1] (values above 1, which
// some detectors write, are clamped to 1); a missing keypoint is (0, 0, 0).
//
// Errors (InputError naming the file, and the person when it is one person's fault): malformed
// JSON, a keypoint array whose length is not 3 x the model's point count, non-numbers or
// non-finite values, negative confidences, a file name without a frame number, two files of one
// frame, a subfolder that matches no camera, two subfolders of one camera.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "vbc/body/body_parts.h"
#include "vbc/geometry/types.h"
#include "vbc/util/json_io.h"

namespace vbc {

// OpenPose's body models. BODY_25 and BODY_25B both have 25 points (BODY_25: 1 = Neck, shoulders
// 2/5; BODY_25B: 1 = LEye, shoulders 5/6, 17 = UpperNeck, 18 = HeadTop); COCO has 18.
enum class KeypointModel { kAuto, kBody25, kBody25B, kCoco18 };
const char* KeypointModelToString(KeypointModel model);  // "auto", "body_25", "body_25b", "coco"
// Throws InputError listing the accepted names.
KeypointModel KeypointModelFromString(const std::string& name);
// Points per person: 25, 25, 18; 0 for kAuto.
int KeypointModelNumPoints(KeypointModel model);

// One detected person: (x, y, confidence) per keypoint of the model; (0, 0, 0) when missing.
struct PersonKeypoints {
  std::vector<Vec3d> points;
};

// All keypoints of a folder.
struct KeypointFrames {
  KeypointModel model = KeypointModel::kAuto;  // the model read (never kAuto after reading)
  std::vector<std::string> cameras;            // the calibration's camera names, in its order
  std::vector<std::filesystem::path> folders;  // per camera: its subfolder ("" when none)
  // [camera][frame] -> the people of that frame, in the file's order.
  std::vector<std::map<int, std::vector<PersonKeypoints>>> frames;
};

// Parses one keypoint file's JSON (any point count, a multiple of 3 values per person); `source`
// names the file in errors. Checks values, not the point count.
std::vector<PersonKeypoints> ParseKeypointJson(const Json& json, const std::string& source);
std::vector<PersonKeypoints> ReadKeypointFile(const std::filesystem::path& path);

// Frame index of a keypoint file name: the last run of digits before ".json" or
// "_keypoints.json"; InputError naming the file when there is none.
int KeypointFrameIndex(const std::filesystem::path& file);

// The camera a keypoint subfolder belongs to (index into camera_names), or -1 when none.
int MatchKeypointFolder(const std::string& folder_name, const std::vector<std::string>& camera_names);

// Tells BODY_25 from BODY_25B from 25-point people (e.g. each frame's most confident person):
// in BODY_25 point 1 (neck) lies midway between the shoulders 2 and 5; in BODY_25B point 1 (left
// eye) lies next to the nose 0. Each person with the needed points votes for the model whose
// reading fits better (distances relative to the shoulder width). InputError naming `source`
// when no person can vote or the votes tie.
KeypointModel DetectBody25Model(const std::vector<PersonKeypoints>& people, const std::string& source);

// Reads a keypoint folder for the given calibration cameras. Cameras without a subfolder get no
// frames (logged). `model`: kAuto detects the model from the point count (18: COCO; 25:
// DetectBody25Model on every file's most confident person); an explicit model must match every
// file's point count. Every file must have the same point count.
KeypointFrames ReadKeypointFolder(const std::filesystem::path& dir,
                                  const std::vector<std::string>& camera_names, KeypointModel model);

// Index of the person with the highest mean confidence, -1 when there is none.
int MostConfidentPerson(const std::vector<PersonKeypoints>& people);

// A canonical joint as the average of keypoints of a model.
struct KeypointJoint {
  int canonical = 0;          // CanonicalJoint as int
  std::vector<int> keypoints; // averaged
};
// The canonical joints with an anatomical counterpart in the model: shoulders, elbows, wrists,
// hips, knees, ankles, neck (BODY_25/COCO: Neck 1; BODY_25B: UpperNeck 17) and pelvis (the mid of
// the two hips). Chest and head have none (BODY_25B's HeadTop is the top of the skull, not the
// head joint) and are left out. InputError for kAuto.
std::vector<KeypointJoint> CanonicalKeypointMap(KeypointModel model);

// One person's canonical joints in pixels. confidence = the minimum of the averaged keypoints'
// confidences, 0 when any of them is missing or the joint is not in the map (pixel then (0, 0)).
struct CanonicalJointPixels {
  std::array<Vec2d, kNumCanonicalJoints> pixel;
  std::array<double, kNumCanonicalJoints> confidence;
};
CanonicalJointPixels CanonicalJointsOfPerson(const PersonKeypoints& person,
                                             const std::vector<KeypointJoint>& map);

}  // namespace vbc
