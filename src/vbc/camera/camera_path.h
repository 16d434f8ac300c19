// Virtual camera paths for rendering: keyframed look-at cameras with smooth interpolation, and the
// presets fixed, orbit and dolly.
//
// A path maps time (seconds) to a look-at pose {position, target, vertical fov}; CameraAt turns the
// pose into a Camera with LookAtCamera (world +Y up, principal point at the image centre).
// Times outside [StartTime(), EndTime()] are clamped to the ends.
//
// Keyframe interpolation: position, target and fov each follow a cubic Hermite spline through the
// keyframes with Catmull-Rom tangents whose knots are the keyframe times (the non-uniform
// Catmull-Rom / Barry-Goldman form):
//   m_i = (h_i d_{i-1} + h_{i-1} d_i) / (h_{i-1} + h_i),  d_i = (p_{i+1} - p_i) / h_i,
//   h_i = t_{i+1} - t_i.
// Knots at the keyframe times (rather than centripetal knots from distances) make the curve C1 in
// time, so the camera's velocity has no jumps at keyframes. The path starts and ends at rest
// (m = 0 at the first and last keyframe), which keeps it C1 across the clamped ends too. The fov's
// tangents are additionally limited (Fritsch-Carlson) so it never overshoots its keyframe values
// and stays inside (1, 179) degrees.
//
// Orbit paths are evaluated in closed form (exactly circular), not through keyframes.
//
// JSON schema (ReadCameraPath / WriteCameraPath):
//   {"type": "keyframes",
//    "keyframes": [{"time_s": 0, "position": [x, y, z], "target": [x, y, z],
//                   "vertical_fov_deg": 40}, ...]}
//   {"type": "fixed", "fixed": {"position": [..], "target": [..], "vertical_fov_deg": 40}}
//   {"type": "orbit", "orbit": {"center": [..], "radius_m": 3, "height_m": 0.5, "turns": 1,
//                               "duration_s": 10, "start_angle_deg": 0, "vertical_fov_deg": 40}}
//   {"type": "dolly", "dolly": {"target": [..], "direction": [..], "start_distance_m": 5,
//                               "end_distance_m": 2.5, "duration_s": 5, "vertical_fov_deg": 40}}
// A preset is stored by its options, which define it; fields left out take the defaults below,
// unknown fields are an error.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "vbc/camera/camera.h"
#include "vbc/geometry/types.h"
#include "vbc/util/json_io.h"

namespace vbc {

enum class CameraPathPreset { kKeyframes, kFixed, kOrbit, kDolly };

// "keyframes", "fixed", "orbit", "dolly".
std::string ToString(CameraPathPreset preset);
// Inverse of ToString (case-insensitive); InputError lists the accepted names.
CameraPathPreset CameraPathPresetFromString(std::string_view name,
                                            const std::string& source = "camera path preset");

// One look-at pose at a time; also the result of evaluating a path.
struct CameraKeyframe {
  // Seconds from the start of the sequence.
  double time_s = 0;
  // Camera centre in world coordinates, metres.
  Vec3d position_in_world = Vec3d(0, 1.5, 4);
  // Point the camera looks at, world coordinates; must differ from the position.
  Vec3d target_in_world = Vec3d(0, 1, 0);
  // Vertical field of view in degrees, in (1, 179).
  double vertical_fov_deg = 40;
};

struct FixedPathOptions {
  // Camera centre in world coordinates, metres.
  Vec3d position_in_world = Vec3d(0, 1.5, 4);
  // Looked-at point in world coordinates; must differ from the position.
  Vec3d target_in_world = Vec3d(0, 1, 0);
  // Vertical field of view in degrees, in (1, 179).
  double vertical_fov_deg = 40;

  void Check() const;  // InputError naming the field, the value and the rule.
};

struct OrbitPathOptions {
  // Centre of the circle, also the looked-at point (an actor's chest height by default).
  Vec3d center_in_world = Vec3d(0, 1, 0);
  // Horizontal distance from the centre, metres; > 0.
  double radius_m = 3.0;
  // Camera height above the centre, metres; any finite value.
  double height_m = 0.5;
  // Number of turns over the duration; != 0, negative turns clockwise seen from above (+Y).
  double turns = 1.0;
  // Length of the orbit, seconds; > 0. The camera starts at time 0.
  double duration_s = 10.0;
  // Starting angle about +Y in degrees: 0 puts the camera on +Z of the centre (in front of an actor
  // in its rest pose); 90 on +X.
  double start_angle_deg = 0.0;
  // Vertical field of view in degrees, in (1, 179).
  double vertical_fov_deg = 40;

  void Check() const;
};

struct DollyPathOptions {
  // Looked-at point in world coordinates.
  Vec3d target_in_world = Vec3d(0, 1, 0);
  // Direction from the target toward the camera; non-zero, normalized on use.
  Vec3d direction = Vec3d(0, 0.1, 1);
  // Distance from the target at time 0 and at duration_s, metres; both > 0.
  double start_distance_m = 5.0;
  double end_distance_m = 2.5;
  // Length of the move, seconds; > 0. It eases in and out (the keyframe spline starts and ends
  // at rest).
  double duration_s = 5.0;
  // Vertical field of view in degrees, in (1, 179).
  double vertical_fov_deg = 40;

  void Check() const;
};

class CameraPath {
 public:
  // A keyframe path. Throws InputError (naming `source` and the keyframe) when there are no
  // keyframes, times do not strictly increase, a value is not finite, the fov is outside (1, 179)
  // or a position equals its target.
  static CameraPath FromKeyframes(std::vector<CameraKeyframe> keyframes,
                                  const std::string& source = "camera path");
  static CameraPath Fixed(const FixedPathOptions& options);
  static CameraPath Orbit(const OrbitPathOptions& options);
  static CameraPath Dolly(const DollyPathOptions& options);

  CameraPathPreset preset() const { return preset_; }
  // The keyframes (for fixed and dolly, those the preset made); empty for an orbit.
  const std::vector<CameraKeyframe>& keyframes() const { return keyframes_; }
  const OrbitPathOptions& orbit_options() const { return orbit_; }
  const FixedPathOptions& fixed_options() const { return fixed_; }
  const DollyPathOptions& dolly_options() const { return dolly_; }

  double StartTime() const;
  double EndTime() const;

  // The pose at `time_s` (clamped to [StartTime(), EndTime()]); its time_s is the clamped time.
  CameraKeyframe Evaluate(double time_s) const;
  // The look-at camera at `time_s` with an image of width x height pixels.
  Camera CameraAt(double time_s, int width, int height,
                  const std::string& name = "camera_path") const;

  Json ToJson() const;
  // `source` names the file in error messages.
  static CameraPath FromJson(const Json& json, const std::string& source);

 private:
  CameraPath() = default;

  CameraPathPreset preset_ = CameraPathPreset::kKeyframes;
  std::vector<CameraKeyframe> keyframes_;
  // Hermite tangents (per second) at each keyframe, from the Catmull-Rom rule above.
  std::vector<Vec3d> position_tangents_;
  std::vector<Vec3d> target_tangents_;
  std::vector<double> fov_tangents_;
  FixedPathOptions fixed_;
  OrbitPathOptions orbit_;
  DollyPathOptions dolly_;
};

CameraPath ReadCameraPath(const std::filesystem::path& path);
void WriteCameraPath(const std::filesystem::path& path, const CameraPath& camera_path);

}  // namespace vbc
