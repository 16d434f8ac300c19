#include "vbc/tracking/markers_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "vbc/camera/qualisys_io.h"
#include "vbc/tracking/keypoints_io.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

// A small TRC: 2 markers, 3 rows, the second marker missing in row 2.
std::string SmallTrc(const std::string& units = "mm", const std::string& num_frames = "3",
                     const std::string& num_markers = "2") {
  return "PathFileType\t4\t(X/Y/Z)\tsmall.trc\n"
         "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
         "30\t30\t" + num_frames + "\t" + num_markers + "\t" + units + "\t30\t1\t3\n"
         "Frame#\tTime\tRHip\t\t\tlhip\t\t\n"
         "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
         "\n"
         "1\t0\t100\t900\t-1400\t300\t910\t-1400\r\n"
         "2\t0.0333\t110\t905\t-1400\t\t\t\n"
         "3\t0.0667\t120\t910\t-1400\t320\t920\t-1400\n";
}

TEST(MarkersIo, ReadsASmallTrcInMetres) {
  const MarkerTrack t = ParseTrc(SmallTrc(), "small.trc");
  EXPECT_EQ(t.names, (std::vector<std::string>{"RHip", "lhip"}));
  EXPECT_EQ(t.rate, 30);
  EXPECT_EQ(t.units, "mm");
  ASSERT_EQ(t.frames.size(), 3u);
  EXPECT_EQ(t.frame_numbers, (std::vector<int>{1, 2, 3}));
  EXPECT_DOUBLE_EQ(t.times[1], 0.0333);
  EXPECT_NEAR((t.frames[0][0] - Vec3d(0.1, 0.9, -1.4)).norm(), 0, 1e-12);
  EXPECT_NEAR((t.frames[2][1] - Vec3d(0.32, 0.92, -1.4)).norm(), 0, 1e-12);
  EXPECT_TRUE(t.frames[1][1].array().isNaN().all());

  // Pelvis = mid of the hips (names case-insensitive); NaN when one is missing.
  const std::vector<MarkerJoint> map = CanonicalMarkerMap(t.names);
  ASSERT_EQ(map.size(), 3u);  // pelvis, left hip, right hip
  const auto j0 = CanonicalJointsOfMarkers(t.frames[0], map);
  EXPECT_NEAR((j0[static_cast<int>(CanonicalJoint::kPelvis)] - Vec3d(0.2, 0.905, -1.4)).norm(), 0, 1e-12);
  EXPECT_NEAR((j0[static_cast<int>(CanonicalJoint::kLeftHip)] - Vec3d(0.3, 0.91, -1.4)).norm(), 0, 1e-12);
  EXPECT_TRUE(j0[static_cast<int>(CanonicalJoint::kNeck)].array().isNaN().all());
  const auto j1 = CanonicalJointsOfMarkers(t.frames[1], map);
  EXPECT_TRUE(j1[static_cast<int>(CanonicalJoint::kPelvis)].array().isNaN().all());
  EXPECT_FALSE(j1[static_cast<int>(CanonicalJoint::kRightHip)].array().isNaN().any());

  EXPECT_EQ(ParseTrc(SmallTrc("m"), "m.trc").frames[0][0], Vec3d(100, 900, -1400));
}

TEST(MarkersIo, MarkerMapPrefersAMidHipMarker) {
  const std::vector<MarkerJoint> map = CanonicalMarkerMap({"RHip", "LHip", "Hip", "Neck", "HEAD", "RWrist", "Nose"});
  auto find = [&](CanonicalJoint j) -> std::vector<int> {
    for (const MarkerJoint& m : map) {
      if (m.canonical == static_cast<int>(j)) return m.markers;
    }
    return {};
  };
  EXPECT_EQ(find(CanonicalJoint::kPelvis), std::vector<int>{2});
  EXPECT_EQ(find(CanonicalJoint::kNeck), std::vector<int>{3});
  EXPECT_TRUE(find(CanonicalJoint::kHead).empty());  // a Head marker is the top of the skull
  EXPECT_EQ(find(CanonicalJoint::kRightWrist), std::vector<int>{5});
  EXPECT_TRUE(find(CanonicalJoint::kLeftWrist).empty());
  EXPECT_TRUE(find(CanonicalJoint::kChest).empty());
}

TEST(MarkersIo, BadInputNamesTheFileLineAndProblem) {
  auto error = [](const std::string& text) { return testing::InputErrorMessage([&] { ParseTrc(text, "bad.trc"); }); };
  std::string e = error(SmallTrc("inch"));
  EXPECT_NE(e.find("bad.trc: line 3"), std::string::npos) << e;
  EXPECT_NE(e.find("Units 'inch'"), std::string::npos) << e;
  e = error(SmallTrc("mm", "4"));
  EXPECT_NE(e.find("NumFrames is 4 but the file has 3 data rows"), std::string::npos) << e;
  e = error(SmallTrc("mm", "3", "3"));
  EXPECT_NE(e.find("NumMarkers is 3 but line 4 names 2 markers"), std::string::npos) << e;
  std::string text = SmallTrc();
  text.replace(text.find("\t905\t"), 5, "\t9o5\t");
  e = error(text);
  EXPECT_NE(e.find("bad.trc: line 8"), std::string::npos) << e;
  EXPECT_NE(e.find("marker 'RHip' Y: '9o5' is not a number"), std::string::npos) << e;
  text = SmallTrc();
  text.replace(text.find("\t320\t920\t-1400"), 15, "\t320");
  e = error(text);
  EXPECT_NE(e.find("bad.trc: line 9: truncated row"), std::string::npos) << e;
  e = error("PathFileType\t4\n");
  EXPECT_NE(e.find("5 header lines"), std::string::npos) << e;
  text = SmallTrc();
  text.replace(text.find("DataRate"), 8, "Rate");
  e = error(text);
  EXPECT_NE(e.find("line 2: missing header field 'DataRate'"), std::string::npos) << e;
  EXPECT_NE(testing::InputErrorMessage([] { ReadTrc("/nonexistent/x.trc"); }).find("x.trc"), std::string::npos);
}

TEST(MarkersIo, AxisConversionIsARotationAndRoundTrips) {
  const Vec3d up_in_trc(0, 1, 0);
  EXPECT_EQ(TrcToCalibrationWorld(up_in_trc, UpAxis::kZ), Vec3d(0, 0, 1));  // TRC +Y up -> world +Z up
  const Vec3d x = TrcToCalibrationWorld(Vec3d::UnitX(), UpAxis::kZ), y = TrcToCalibrationWorld(Vec3d::UnitY(), UpAxis::kZ),
              z = TrcToCalibrationWorld(Vec3d::UnitZ(), UpAxis::kZ);
  EXPECT_EQ(x.cross(y), z);  // right-handed stays right-handed
  const Vec3d p(0.3, -1.2, 2.5);
  EXPECT_EQ(CalibrationWorldToTrc(TrcToCalibrationWorld(p, UpAxis::kZ), UpAxis::kZ), p);
  EXPECT_EQ(TrcToCalibrationWorld(p, UpAxis::kY), p);
  EXPECT_EQ(UpAxisFromString("Z"), UpAxis::kZ);
  EXPECT_NE(testing::InputErrorMessage([] { UpAxisFromString("x"); }).find("y or z"), std::string::npos);
}

// Median distance (px) between TRC joints projected into `camera` and the keypoints of the most
// confident person, over the joints both map; -1 when none.
double MedianReprojection(const Camera& camera, const std::vector<Vec3d>& markers, const std::vector<MarkerJoint>& marker_map,
                          const std::vector<PersonKeypoints>& people, KeypointModel model, UpAxis up) {
  const int best = MostConfidentPerson(people);
  if (best < 0) return -1;
  const auto joints = CanonicalJointsOfMarkers(markers, marker_map);
  const CanonicalJointPixels pixels = CanonicalJointsOfPerson(people[best], CanonicalKeypointMap(model));
  std::vector<double> d;
  for (int c = 0; c < kNumCanonicalJoints; ++c) {
    if (pixels.confidence[c] <= 0 || joints[c].array().isNaN().any()) continue;
    Vec2d pixel;
    if (!camera.Project(TrcToCalibrationWorld(joints[c], up), &pixel)) {
      d.push_back(1e9);
      continue;
    }
    d.push_back((pixel - pixels.pixel[c]).norm());
  }
  if (d.empty()) return -1;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

// The Pose2Sim demo: the TRC's markers, taken into the Z-up Qualisys world, project onto the
// BODY_25B keypoints. Measured: median 11.3 px at keypoint frame 50 in cam01 (TRC Frame# 51,
// row 50); over all 4 cameras and frames 11.4 px with TRC Frame# = keypoint frame + 1 against
// 14.2 px with Frame# = keypoint frame: the TRC's Frame# 1 is keypoint file 0000. Without the axis
// conversion the median is about 1080 px.
TEST(MarkersIo, Pose2SimDemoMarkersProjectOntoItsKeypoints) {
  const fs::path demo = testing::SharedDataDir() / "multiview/pose2sim-demo/Demo_SinglePerson";
  VBC_REQUIRE_FILE(demo / "pose-3d" / "Balancing_for_IK.trc");
  VBC_REQUIRE_FILE(demo / "calibration" / "Calib.qca.txt");
  VBC_REQUIRE_FILE(demo / "pose" / "cam01_json" / "cam01.0050.json");
  const MarkerTrack trc = ReadTrc(demo / "pose-3d" / "Balancing_for_IK.trc");
  EXPECT_EQ(trc.names.size(), 21u);
  ASSERT_EQ(trc.frames.size(), 100u);
  EXPECT_EQ(trc.rate, 60);
  EXPECT_EQ(trc.units, "m");
  EXPECT_EQ(trc.frame_numbers.front(), 1);
  const std::vector<MarkerJoint> marker_map = CanonicalMarkerMap(trc.names);
  EXPECT_EQ(marker_map.size(), 14u);  // all but chest and head (its Head marker is the skull top)

  const std::vector<Camera> cameras = ReadQualisysCalibration(demo / "calibration" / "Calib.qca.txt");
  ASSERT_EQ(cameras.size(), 4u);
  std::vector<std::string> names;
  for (const Camera& c : cameras) names.push_back(c.name);
  const KeypointFrames keypoints = ReadKeypointFolder(demo / "pose", names, KeypointModel::kAuto);
  ASSERT_EQ(keypoints.model, KeypointModel::kBody25B);
  ASSERT_EQ(names[0], "cam01");

  // Keypoint frame 50 in cam01 against TRC row 50 (Frame# 51).
  const double median_50 = MedianReprojection(cameras[0], trc.frames[50], marker_map, keypoints.frames[0].at(50),
                                              keypoints.model, UpAxis::kZ);
  std::cout << "cam01 keypoint frame 50 vs TRC Frame# 51: median " << median_50 << " px\n";
  EXPECT_GE(median_50, 0);
  EXPECT_LT(median_50, 25);
  const double unconverted = MedianReprojection(cameras[0], trc.frames[50], marker_map, keypoints.frames[0].at(50),
                                                keypoints.model, UpAxis::kY);
  std::cout << "without the axis conversion: median " << unconverted << " px\n";
  EXPECT_GT(unconverted, 100);

  // Which numbering matches: keypoint frame k against TRC row k (Frame# k + 1) or row k - 1 (Frame# k).
  std::vector<double> same_row, previous_row;
  for (size_t c = 0; c < cameras.size(); ++c) {
    for (int k = 1; k < 100; ++k) {
      if (!keypoints.frames[c].count(k)) continue;
      const double a = MedianReprojection(cameras[c], trc.frames[k], marker_map, keypoints.frames[c].at(k),
                                          keypoints.model, UpAxis::kZ);
      const double b = MedianReprojection(cameras[c], trc.frames[k - 1], marker_map, keypoints.frames[c].at(k),
                                          keypoints.model, UpAxis::kZ);
      if (a >= 0 && b >= 0) {
        same_row.push_back(a);
        previous_row.push_back(b);
      }
    }
  }
  ASSERT_FALSE(same_row.empty());
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  std::cout << "all cameras: Frame# = keypoint frame + 1: median " << median(same_row)
            << " px; Frame# = keypoint frame: " << median(previous_row) << " px\n";
  EXPECT_LT(median(same_row), median(previous_row));
}

}  // namespace
}  // namespace vbc
