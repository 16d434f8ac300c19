#include "vbc/tracking/keypoints_io.h"

#include <gtest/gtest.h>

#include <fstream>

#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// A BODY_25B person standing upright, 25 points; `dx` shifts it.
std::vector<double> Body25B(double dx, double confidence) {
  std::vector<Vec2d> p(25, Vec2d(0, 0));
  p[0] = {100, 50};   // nose
  p[1] = {95, 45};    // left eye
  p[2] = {105, 45};   // right eye
  p[3] = {90, 48};
  p[4] = {110, 48};
  p[5] = {80, 80};    // left shoulder
  p[6] = {120, 80};   // right shoulder
  p[7] = {75, 110};
  p[8] = {125, 110};
  p[9] = {72, 140};
  p[10] = {128, 140};
  p[11] = {90, 150};  // left hip
  p[12] = {110, 150}; // right hip
  p[13] = {90, 200};
  p[14] = {110, 200};
  p[15] = {90, 250};
  p[16] = {110, 250};
  p[17] = {100, 70};  // upper neck
  p[18] = {100, 20};  // head top
  for (int i = 19; i < 25; ++i) p[i] = {100 + i, 255};
  std::vector<double> v;
  for (const Vec2d& q : p) {
    v.push_back(q.x() + dx);
    v.push_back(q.y());
    v.push_back(confidence);
  }
  return v;
}

// The same person in BODY_25 order.
std::vector<double> Body25(double confidence) {
  const std::vector<double> b = Body25B(0, confidence);
  auto at = [&](int i) { return std::vector<double>{b[3 * i], b[3 * i + 1], b[3 * i + 2]}; };
  // BODY_25 index -> BODY_25B index (8 MidHip is computed).
  const int from_b[25] = {0, 17, 6, 8, 10, 5, 7, 9, -1, 12, 14, 16, 11, 13, 15, 2, 1, 4, 3, 19, 20, 21, 22, 23, 24};
  std::vector<double> v;
  for (int i = 0; i < 25; ++i) {
    std::vector<double> q = from_b[i] >= 0 ? at(from_b[i]) : std::vector<double>{100, 150, confidence};
    if (i == 1) q = {100, 80, confidence};  // the neck between the shoulders
    v.insert(v.end(), q.begin(), q.end());
  }
  return v;
}

std::string PeopleJson(const std::vector<std::vector<double>>& people) {
  Json j;
  j["version"] = 1.3;
  j["people"] = Json::array();
  for (const auto& p : people) j["people"].push_back({{"person_id", {-1}}, {"pose_keypoints_2d", p}});
  return j.dump();
}

TEST(KeypointsIo, ModelNamesRoundTripAndBadNamesListTheAccepted) {
  for (KeypointModel m : {KeypointModel::kAuto, KeypointModel::kBody25, KeypointModel::kBody25B, KeypointModel::kCoco18}) {
    EXPECT_EQ(KeypointModelFromString(KeypointModelToString(m)), m);
  }
  const std::string e = testing::InputErrorMessage([] { KeypointModelFromString("halpe"); });
  EXPECT_NE(e.find("body_25b"), std::string::npos) << e;
}

TEST(KeypointsIo, FrameIndexIsTheLastRunOfDigits) {
  EXPECT_EQ(KeypointFrameIndex("cam01.0012.json"), 12);
  EXPECT_EQ(KeypointFrameIndex("video2_000000000034_keypoints.json"), 34);
  EXPECT_EQ(KeypointFrameIndex("x/cam3_7.json"), 7);
  EXPECT_NE(testing::InputErrorMessage([] { KeypointFrameIndex("cam_keypoints.json"); }).find("no frame number"),
            std::string::npos);
}

TEST(KeypointsIo, FoldersMatchCamerasByNameOrPrefix) {
  const std::vector<std::string> cams = {"cam01", "cam02", "cam0"};
  EXPECT_EQ(MatchKeypointFolder("cam01", cams), 0);
  EXPECT_EQ(MatchKeypointFolder("cam01_json", cams), 0);
  EXPECT_EQ(MatchKeypointFolder("cam02.keypoints", cams), 1);
  EXPECT_EQ(MatchKeypointFolder("cam0_json", cams), 2);
  EXPECT_EQ(MatchKeypointFolder("cam011", cams), -1);  // followed by a digit
  EXPECT_EQ(MatchKeypointFolder("cam03_json", cams), -1);
}

TEST(KeypointsIo, ReadsAFolderAndDetectsBody25B) {
  const fs::path dir = testing::TempDir("keypoints_b") / "pose";
  fs::remove_all(dir);
  WriteText(dir / "c1_json" / "c1.0000.json", PeopleJson({Body25B(0, 0.3), Body25B(200, 0.9)}));
  WriteText(dir / "c1_json" / "c1.0001.json", PeopleJson({}));
  WriteText(dir / "c2" / "vid_000000000005_keypoints.json", PeopleJson({Body25B(10, 0.8)}));
  WriteText(dir / "c2" / "notes.txt", "ignored");
  const KeypointFrames k = ReadKeypointFolder(dir, {"c1", "c2", "c3"}, KeypointModel::kAuto);
  EXPECT_EQ(k.model, KeypointModel::kBody25B);
  ASSERT_EQ(k.frames.size(), 3u);
  ASSERT_EQ(k.frames[0].size(), 2u);
  ASSERT_EQ(k.frames[0].at(0).size(), 2u);
  EXPECT_TRUE(k.frames[0].at(1).empty());
  EXPECT_DOUBLE_EQ(k.frames[0].at(0)[1].points[5].x(), 280);
  EXPECT_DOUBLE_EQ(k.frames[0].at(0)[1].points[5].z(), 0.9);
  ASSERT_EQ(k.frames[1].count(5), 1u);
  EXPECT_TRUE(k.frames[2].empty());  // no folder: allowed
  EXPECT_EQ(MostConfidentPerson(k.frames[0].at(0)), 1);
  EXPECT_EQ(MostConfidentPerson({}), -1);

  // Canonical joints of the BODY_25B person.
  const CanonicalJointPixels j = CanonicalJointsOfPerson(k.frames[0].at(0)[1], CanonicalKeypointMap(k.model));
  EXPECT_EQ(j.pixel[static_cast<int>(CanonicalJoint::kPelvis)], Vec2d(300, 150));
  EXPECT_EQ(j.pixel[static_cast<int>(CanonicalJoint::kNeck)], Vec2d(300, 70));
  EXPECT_EQ(j.pixel[static_cast<int>(CanonicalJoint::kLeftWrist)], Vec2d(272, 140));
  EXPECT_EQ(j.pixel[static_cast<int>(CanonicalJoint::kRightAnkle)], Vec2d(310, 250));
  EXPECT_DOUBLE_EQ(j.confidence[static_cast<int>(CanonicalJoint::kRightAnkle)], 0.9);
  EXPECT_EQ(j.confidence[static_cast<int>(CanonicalJoint::kHead)], 0);
  EXPECT_EQ(j.confidence[static_cast<int>(CanonicalJoint::kChest)], 0);
}

TEST(KeypointsIo, DetectsBody25AndCoco) {
  const fs::path dir = testing::TempDir("keypoints_25") / "pose";
  fs::remove_all(dir);
  WriteText(dir / "a" / "a_0.json", PeopleJson({Body25(0.7)}));
  const KeypointFrames k = ReadKeypointFolder(dir, {"a"}, KeypointModel::kAuto);
  EXPECT_EQ(k.model, KeypointModel::kBody25);
  // The BODY_25 and BODY_25B readings of the same person give the same canonical joints.
  const CanonicalJointPixels j25 = CanonicalJointsOfPerson(k.frames[0].at(0)[0], CanonicalKeypointMap(KeypointModel::kBody25));
  PersonKeypoints b;
  const std::vector<double> v = Body25B(0, 0.7);
  for (int i = 0; i < 25; ++i) b.points.emplace_back(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  const CanonicalJointPixels j25b = CanonicalJointsOfPerson(b, CanonicalKeypointMap(KeypointModel::kBody25B));
  for (int c = 0; c < kNumCanonicalJoints; ++c) {
    if (c == static_cast<int>(CanonicalJoint::kNeck)) continue;  // neck vs upper neck differ
    EXPECT_EQ(j25.pixel[c], j25b.pixel[c]) << CanonicalJointName(static_cast<CanonicalJoint>(c));
    EXPECT_EQ(j25.confidence[c], j25b.confidence[c]);
  }

  const fs::path coco = testing::TempDir("keypoints_coco") / "pose";
  fs::remove_all(coco);
  WriteText(coco / "a" / "a_3.json", PeopleJson({std::vector<double>(54, 0.5)}));
  EXPECT_EQ(ReadKeypointFolder(coco, {"a"}, KeypointModel::kAuto).model, KeypointModel::kCoco18);
  EXPECT_EQ(ReadKeypointFolder(coco, {"a"}, KeypointModel::kCoco18).model, KeypointModel::kCoco18);
  const std::string e = testing::InputErrorMessage([&] { ReadKeypointFolder(coco, {"a"}, KeypointModel::kBody25); });
  EXPECT_NE(e.find("a_3.json"), std::string::npos) << e;
  EXPECT_NE(e.find("person 0"), std::string::npos) << e;
}

TEST(KeypointsIo, MissingKeypointGivesZeroConfidence) {
  PersonKeypoints p;
  const std::vector<double> v = Body25B(0, 0.6);
  for (int i = 0; i < 25; ++i) p.points.emplace_back(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  p.points[12] = Vec3d::Zero();  // right hip missing
  p.points[11].z() = 0.2;
  const CanonicalJointPixels j = CanonicalJointsOfPerson(p, CanonicalKeypointMap(KeypointModel::kBody25B));
  EXPECT_EQ(j.confidence[static_cast<int>(CanonicalJoint::kPelvis)], 0);
  EXPECT_EQ(j.confidence[static_cast<int>(CanonicalJoint::kRightHip)], 0);
  EXPECT_DOUBLE_EQ(j.confidence[static_cast<int>(CanonicalJoint::kLeftHip)], 0.2);
}

TEST(KeypointsIo, BadInputNamesTheFileAndPerson) {
  const fs::path dir = testing::TempDir("keypoints_bad");
  auto error = [&](const std::string& text) {
    WriteText(dir / "f.0001.json", text);
    return testing::InputErrorMessage([&] { ReadKeypointFile(dir / "f.0001.json"); });
  };
  std::vector<double> negative = Body25B(0, 0.5);
  negative[3 * 4 + 2] = -0.1;
  std::string e = error(PeopleJson({Body25B(0, 0.5), negative}));
  EXPECT_NE(e.find("f.0001.json"), std::string::npos) << e;
  EXPECT_NE(e.find("person 1, keypoint 4"), std::string::npos) << e;
  EXPECT_NE(e.find("negative confidence"), std::string::npos) << e;
  e = error(PeopleJson({std::vector<double>(74, 0.5)}));
  EXPECT_NE(e.find("person 0"), std::string::npos) << e;
  EXPECT_NE(e.find("74 values"), std::string::npos) << e;
  e = error(R"({"people": [{"pose_keypoints_2d": [1, NaN, 0.5]}]})");
  EXPECT_NE(e.find("f.0001.json"), std::string::npos) << e;
  e = error(R"({"people": [{"pose_keypoints_2d": [1, null, 0.5]}]})");
  EXPECT_NE(e.find("person 0, keypoint 0"), std::string::npos) << e;
  e = error(R"({"people": [{"pose_keypoints_2d": [1, 1e999, 0.5]}]})");
  EXPECT_NE(e.find("f.0001.json"), std::string::npos) << e;
  e = error(R"({"people": 3})");
  EXPECT_NE(e.find("expected an array"), std::string::npos) << e;
  e = error(R"({"people": [{"x": 1}]})");
  EXPECT_NE(e.find("person 0"), std::string::npos) << e;
}

TEST(KeypointsIo, BadFoldersNameTheFolderAndTheCameras) {
  const fs::path dir = testing::TempDir("keypoints_folders") / "pose";
  fs::remove_all(dir);
  WriteText(dir / "c1_json" / "c1.0000.json", PeopleJson({Body25B(0, 0.5)}));
  WriteText(dir / "c9_json" / "c9.0000.json", PeopleJson({Body25B(0, 0.5)}));
  std::string e = testing::InputErrorMessage([&] { ReadKeypointFolder(dir, {"c1", "c2"}, KeypointModel::kAuto); });
  EXPECT_NE(e.find("c9_json"), std::string::npos) << e;
  EXPECT_NE(e.find("c1, c2"), std::string::npos) << e;
  fs::remove_all(dir / "c9_json");
  WriteText(dir / "c1" / "c1.0000.json", PeopleJson({Body25B(0, 0.5)}));
  e = testing::InputErrorMessage([&] { ReadKeypointFolder(dir, {"c1", "c2"}, KeypointModel::kAuto); });
  EXPECT_NE(e.find("second keypoint folder of camera 'c1'"), std::string::npos) << e;
  fs::remove_all(dir / "c1");
  WriteText(dir / "c1_json" / "c1_0.json", PeopleJson({}));
  e = testing::InputErrorMessage([&] { ReadKeypointFolder(dir, {"c1", "c2"}, KeypointModel::kAuto); });
  EXPECT_NE(e.find("second file of frame 0"), std::string::npos) << e;
  fs::remove(dir / "c1_json" / "c1_0.json");
  WriteText(dir / "c1_json" / "c1.0001.json", PeopleJson({std::vector<double>(54, 0.5)}));
  e = testing::InputErrorMessage([&] { ReadKeypointFolder(dir, {"c1", "c2"}, KeypointModel::kAuto); });
  EXPECT_NE(e.find("c1.0001.json"), std::string::npos) << e;
  EXPECT_NE(e.find("18 keypoints"), std::string::npos) << e;
}

TEST(KeypointsIo, Pose2SimDemoIsBody25B) {
  const fs::path dir = testing::SharedDataDir() / "multiview/pose2sim-demo/Demo_SinglePerson/pose";
  VBC_REQUIRE_FILE(dir / "cam01_json" / "cam01.0050.json");
  const KeypointFrames k = ReadKeypointFolder(dir, {"cam01", "cam02", "cam03", "cam04"}, KeypointModel::kAuto);
  EXPECT_EQ(k.model, KeypointModel::kBody25B);
  for (size_t c = 0; c < 4; ++c) {
    EXPECT_EQ(k.frames[c].size(), 100u) << k.cameras[c];
    EXPECT_EQ(k.frames[c].begin()->first, 0);
  }
  // cam01.0050.json: the first person is the most confident one (its nose is the first triple).
  const auto& people = k.frames[0].at(50);
  ASSERT_GE(people.size(), 2u);
  EXPECT_EQ(MostConfidentPerson(people), 0);
  EXPECT_NEAR(people[0].points[0].x(), 762.901, 1e-9);
  EXPECT_NEAR(people[0].points[0].z(), 0.690634, 1e-9);
}

}  // namespace
}  // namespace vbc
