// Reader of OpenSim / Pose2Sim TRC marker files (3D marker trajectories), the mapping of their
// marker names onto vbc's canonical joints, and their axis convention.
//
// TRC layout (tab-separated):
//   line 1  PathFileType  4  (X/Y/Z)  <file name>
//   line 2  DataRate  CameraRate  NumFrames  NumMarkers  Units  OrigDataRate  ...   (names)
//   line 3  60        60          100        21          m      60            ...   (values)
//   line 4  Frame#  Time  RHip  <empty>  <empty>  RKnee  <empty>  <empty>  ...
//   line 5  <empty> <empty> X1  Y1  Z1  X2  Y2  Z2 ...
//   (optional blank line), then one row per frame: Frame#  Time  x1 y1 z1 x2 y2 z2 ...
// A missing coordinate is an empty field (read as NaN). Units m, cm or mm; points are returned in
// metres, in the file's axes (OpenSim: +Y up; see TrcToCalibrationWorld).
// Pose2Sim numbers TRC rows from Frame# 1 for its keypoint file 0000: row i is keypoint frame i
// (markers_io_test.cc measures both pairings on the demo).
// Errors (InputError naming the file and the line): a missing header field, unknown units,
// a non-numeric value (naming the marker and axis), a truncated row, a NumFrames or NumMarkers
// that disagrees with the data (saying which).
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "vbc/body/body_parts.h"
#include "vbc/geometry/types.h"

namespace vbc {

struct MarkerTrack {
  std::vector<std::string> names;  // marker names, in file order
  double rate = 0;                 // DataRate, frames per second
  std::string units;               // the file's units ("m", "cm", "mm"); points are in metres
  std::vector<int> frame_numbers;  // the Frame# column per row
  std::vector<double> times;       // the Time column per row, seconds
  // [row][marker], metres, the file's axes; NaN components when missing.
  std::vector<std::vector<Vec3d>> frames;
};

MarkerTrack ReadTrc(const std::filesystem::path& path);
// Parses TRC text; `source` names it in errors.
MarkerTrack ParseTrc(const std::string& text, const std::string& source);

// A canonical joint as the average of markers.
struct MarkerJoint {
  int canonical = 0;         // CanonicalJoint as int
  std::vector<int> markers;  // indices into MarkerTrack::names, averaged
};
// Canonical joints found among Pose2Sim/OpenSim marker names (case-insensitive): RHip LHip RKnee
// LKnee RAnkle LAnkle RShoulder LShoulder RElbow LElbow RWrist LWrist Neck; pelvis = a marker
// named Hip, Pelvis or MidHip when present, else the mid of RHip and LHip. Joints without
// markers are left out: the chest always, and the head (Pose2Sim's Head marker is BODY_25B's
// HeadTop, the top of the skull, about 19 cm above the head joint on the Pose2Sim demo).
std::vector<MarkerJoint> CanonicalMarkerMap(const std::vector<std::string>& names);

// One row's canonical joints (metres, the file's axes); NaN for joints not in the map or with a
// missing marker.
std::array<Vec3d, kNumCanonicalJoints> CanonicalJointsOfMarkers(const std::vector<Vec3d>& markers,
                                                                const std::vector<MarkerJoint>& map);

// Up axis of a calibration world.
enum class UpAxis { kY, kZ };
const char* UpAxisToString(UpAxis axis);  // "y", "z"
UpAxis UpAxisFromString(const std::string& name);  // InputError listing the accepted names

// TRC files are +Y up (OpenSim). Pose2Sim writes them from its Z-up calibration world with a
// cyclic permutation of the axes (common.py zup2yup: trc = (y, z, x) of the world), which keeps
// the handedness. TrcToCalibrationWorld undoes it for a Z-up calibration (world = (z, x, y) of
// the TRC point); for a Y-up calibration the point is unchanged. Verified on the Pose2Sim demo
// (markers_io_test.cc): TRC markers projected with the Qualisys calibration land on the 2D
// keypoints.
Vec3d TrcToCalibrationWorld(const Vec3d& point_in_trc, UpAxis calibration_up);
Vec3d CalibrationWorldToTrc(const Vec3d& point_in_world, UpAxis calibration_up);

}  // namespace vbc
