// EasyMocap keypoints3d folders: known answers for the canonical joints, and bad input.
#include "vbc/tracking/keypoints3d_io.h"

#include <gtest/gtest.h>

#include <fstream>

#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {
namespace fs = std::filesystem;

// A body25 person whose keypoint k is at (k, 2k, 3k) / 100, confidence 0.9 (keypoint 4, the right
// wrist, missing).
std::string Body25Person(int id) {
  std::string points;
  for (int k = 0; k < 25; ++k) {
    points += fmt::format("{}[{}, {}, {}, {}]", k ? ", " : "", k / 100.0, 2 * k / 100.0, 3 * k / 100.0, k == 4 ? 0.0 : 0.9);
  }
  return fmt::format("{{\"id\": {}, \"keypoints3d\": [{}]}}", id, points);
}

void Write(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

TEST(Keypoints3dIo, ReadsFramesPeopleAndTheCanonicalJoints) {
  const fs::path dir = testing::TempDir("keypoints3d");
  fs::remove_all(dir);
  fs::create_directories(dir);
  Write(dir / "000000.json", "[" + Body25Person(0) + "]");
  Write(dir / "000002.json", "[" + Body25Person(3) + ", " + Body25Person(0) + "]");
  const Keypoints3dFrames read = ReadKeypoints3dFolder(dir);
  EXPECT_EQ(read.model, KeypointModel::kBody25);
  ASSERT_EQ(read.frames.size(), 2u);
  ASSERT_EQ(read.frames.at(2).size(), 2u);
  EXPECT_EQ(read.frames.at(2)[0].id, 3);
  const auto joints = CanonicalJointsOfPerson3d(read.frames.at(0)[0], CanonicalKeypointMap(KeypointModel::kBody25), 0.05);
  // BODY_25: right shoulder 2, right elbow 3, right wrist 4 (missing), pelvis = mid of hips 9 and 12.
  const Vec3d shoulder = joints[static_cast<int>(CanonicalJoint::kRightShoulder)];
  EXPECT_NEAR(shoulder.x(), 0.02, 1e-12);
  EXPECT_NEAR(shoulder.z(), 0.06, 1e-12);
  EXPECT_FALSE(joints[static_cast<int>(CanonicalJoint::kRightWrist)].allFinite());
  EXPECT_NEAR(joints[static_cast<int>(CanonicalJoint::kPelvis)].x(), (0.09 + 0.12) / 2, 1e-12);
}

TEST(Keypoints3dIo, BadFilesNameTheFileAndTheProblem) {
  const fs::path dir = testing::TempDir("keypoints3d_bad");
  fs::remove_all(dir);
  fs::create_directories(dir);
  EXPECT_THROW(ReadKeypoints3dFolder(dir), InputError);  // empty
  EXPECT_THROW(ReadKeypoints3dFolder(dir / "nope"), InputError);
  Write(dir / "000000.json", "[{\"id\": 0, \"keypoints3d\": [[1, 2]]}]");
  try {
    ReadKeypoints3dFolder(dir);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000000.json"), std::string::npos) << e.what();
  }
  Write(dir / "000000.json", "[{\"id\": 0, \"keypoints3d\": [[1, 2, 3, 1]]}]");  // 1 point: no model
  EXPECT_THROW(ReadKeypoints3dFolder(dir), InputError);
  Write(dir / "000000.json", "{\"people\": []}");
  EXPECT_THROW(ReadKeypoints3dFolder(dir), InputError);
  Write(dir / "000000.json", "[" + Body25Person(0) + "]");
  Write(dir / "frame.json", "[]");
  EXPECT_THROW(ReadKeypoints3dFolder(dir), InputError);  // no frame number
}

}  // namespace
}  // namespace vbc
