// Reading and writing camera calibrations: our JSON format and EasyMocap's OpenCV-YAML pair.
//
// 1. vbc JSON (one file, e.g. cameras.json):
//      {"cameras": [{"name": "c0", "width": 1920, "height": 1080,
//                    "fx": 1000, "fy": 1000, "cx": 959.5, "cy": 539.5,
//                    "dist": [k1, k2, p1, p2, k3],
//                    "R": [r00, r01, r02, r10, ..., r22],   // cam_from_world, row-major
//                    "t": [tx, ty, tz]}]}                  // cam_from_world, metres
//    "dist" may be omitted (no distortion). Camera names must be unique and non-empty.
//
// 2. EasyMocap (https://github.com/zju3dv/EasyMocap, mytools/camera_utils.py): two cv::FileStorage
//    YAML files, usually intri.yml and extri.yml in one folder. They are read by vbc's reader of
//    the YAML subset OpenCV writes (opencv_yaml.h; no OpenCV parser reads them) and written with
//    cv::FileStorage.
//      intri.yml:  names: ["c0", ...]      sequence of camera names (strings; integers are taken
//                                          in their decimal form)
//                  K_<name>:    3x3 intrinsic matrix (skew must be zero)
//                  dist_<name>: 1xN or Nx1 with N in {4, 5, 8}: k1 k2 p1 p2 [k3 [k4 k5 k6]];
//                               k4..k6 must be zero (our model has five). `D_<name>` is accepted
//                               as an alternative key; when both are absent there is no distortion.
//                  H_<name>, W_<name>: optional image height and width (newer EasyMocap writes
//                               them). Without them the size is ReadOptions::default_width/height
//                               when set, else derived from the principal point as
//                               (2 cx + 1) x (2 cy + 1) rounded, which inverts our convention that
//                               the principal point of a centred camera is ((W-1)/2, (H-1)/2).
//      extri.yml:  names (optional; intri.yml's list is the one used)
//                  Rot_<name>: 3x3 rotation cam_from_world
//                  R_<name>:   3x1 (or 1x3) Rodrigues vector of the same rotation, or a 3x3 matrix.
//                              Rot_ is preferred when present; when both are given they must
//                              agree (to ReadOptions::rotation_agreement_tol).
//                  T_<name>:   3x1 (or 1x3) translation cam_from_world, metres.
//    Writing produces both files (K_, dist_ 1x5, H_, W_ / names, R_ Rodrigues, Rot_, T_), each
//    atomically; camera names must then be valid YAML keys (letters, digits, '_' and '-').
//
// Every reader validates each camera with Camera::Check and throws InputError naming the file,
// the camera (and for YAML the line) and the problem (missing key, wrong matrix shape, NaN, not a
// rotation).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vbc/camera/camera.h"
#include "vbc/util/json_io.h"

namespace vbc {

struct CalibrationReadOptions {
  // Image width in pixels for EasyMocap cameras without W_<name>; 0 = derive from cx (2 cx + 1).
  int default_width = 0;
  // Image height in pixels for EasyMocap cameras without H_<name>; 0 = derive from cy (2 cy + 1).
  int default_height = 0;
  // Largest Frobenius norm of Rot_ - Rodrigues(R_) accepted when both are given; > 0. Files written
  // with cv::Rodrigues (EasyMocap) differ by up to ~3e-5 for rotations near 180 degrees.
  double rotation_agreement_tol = 1e-4;

  // Throws InputError naming the field, the value and the rule.
  void Check() const;
};

// ---- vbc JSON ----------------------------------------------------------------------------------

// One camera as a JSON object (the element of "cameras" above).
Json CameraToJson(const Camera& camera);
// Parses one camera object; `source` (file name) and `index` are used in error messages.
Camera CameraFromJson(const Json& object, const std::string& source, int index);

std::vector<Camera> ReadCamerasJson(const std::filesystem::path& path);
// Checks every camera (InputError naming the camera) and writes the file atomically.
void WriteCamerasJson(const std::filesystem::path& path, const std::vector<Camera>& cameras);

// ---- EasyMocap intri.yml / extri.yml -----------------------------------------------------------

std::vector<Camera> ReadCamerasEasyMocap(const CalibrationReadOptions& options,
                                         const std::filesystem::path& intri_path,
                                         const std::filesystem::path& extri_path);
// Checks every camera and its name, then writes both files atomically (each one on its own:
// a failure writing extri.yml leaves a complete new intri.yml beside the old extri.yml).
void WriteCamerasEasyMocap(const std::vector<Camera>& cameras,
                           const std::filesystem::path& intri_path,
                           const std::filesystem::path& extri_path);

// ---- Either form by path -----------------------------------------------------------------------

// Loads cameras from
//   - a .json file (vbc JSON),
//   - a folder holding intri.yml and extri.yml (EasyMocap), or
//   - an EasyMocap intrinsics file (.yml/.yaml whose name contains "intri"); the extrinsics are the
//     sibling with "intri" replaced by "extri" (intri.yml -> extri.yml).
// Throws InputError naming the path and the accepted forms otherwise.
std::vector<Camera> ReadCameras(const CalibrationReadOptions& options,
                                const std::filesystem::path& path);
inline std::vector<Camera> ReadCameras(const std::filesystem::path& path) {
  return ReadCameras(CalibrationReadOptions(), path);
}

}  // namespace vbc
