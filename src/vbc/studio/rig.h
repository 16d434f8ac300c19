// Camera rigs of the virtual studio (DESIGN.md §6): the paper's 12-camera studio (Xu et al. 2011,
// §7: 12 cameras around the actor, 1296 x 972, 45 fps) and a small 8-camera preset for demos and
// tests; any rig from a calibration file. Rigs are fixed in the world: every camera is aimed at
// RigOptions::target_in_world, the centre of the capture volume (the actor stands at the origin).
//
// Rig cameras have no lens distortion (the studio renders undistorted images); cameras loaded from a
// file keep theirs, but the studio renderer ignores it (raster/rasterizer.h).
#pragma once

#include <string>
#include <vector>

#include "vbc/camera/camera.h"
#include "vbc/geometry/types.h"

namespace vbc {

enum class RigPreset {
  kPaper12,  // "paper12": 12 cameras at two heights, 1296 x 972, 45 fps
  kSmall8,   // "small8": 8 cameras at alternating heights, 640 x 480, 30 fps
};
std::string ToString(RigPreset preset);
// Throws InputError listing the accepted names.
RigPreset RigPresetFromString(const std::string& name);
// True when `name` is a preset name (LoadRig's test before it tries a file).
bool IsRigPresetName(const std::string& name);

struct RigOptions {
  // Point every camera looks at, world metres: the middle of a standing actor.
  Vec3d target_in_world = Vec3d(0, 0.9, 0);
  // Horizontal distance of every camera from the target, metres; > 0.5.
  double radius_m = 4.0;
  // Heights of the low and high camera rings above the floor, metres; each > 0.
  double low_height_m = 1.0;
  double high_height_m = 2.2;
  // Azimuth of the first camera, degrees from +Z (the actor's front at rest) toward +X.
  double azimuth_offset_deg = 0;
  // Vertical field of view in degrees shared by all cameras, in (1, 120); 0 = fit the capture
  // volume below into every camera with `fit_margin` to spare.
  double vertical_fov_deg = 0;
  // The capture volume the automatic field of view fits: a vertical cylinder on the floor under the
  // target, `fit_height_m` tall (a 1.8 m actor with raised arms and a small jump) and
  // `fit_radius_m` in radius (arms stretched out, a step aside); metres, > 0.
  double fit_height_m = 2.3;
  double fit_radius_m = 0.4;
  // Relative margin around the fitted volume, [0, 1).
  double fit_margin = 0.05;

  // Throws InputError naming the field, the value and the broken rule.
  void Check() const;
};

// The cameras of a preset, named "cam00", "cam01", ... in azimuth order.
// paper12: 12 cameras 30 degrees apart, alternating between the low and the high ring (6 each,
// interleaved azimuths), 1296 x 972. small8: 8 cameras 45 degrees apart, alternating heights,
// 640 x 480. All share one focal length; principal points at the image centres; no distortion.
std::vector<Camera> MakeRig(RigPreset preset, const RigOptions& options = RigOptions());

// Frame rate of a preset, frames per second (paper12: 45, as in the paper; small8: 30).
double RigFps(RigPreset preset);

// A preset name (default RigOptions), or a calibration file / folder read with ReadCameras
// (camera/calibration_io.h: cameras.json, an EasyMocap folder or intri.yml). Throws InputError
// naming the argument and the accepted forms when it is neither.
std::vector<Camera> LoadRig(const std::string& name_or_file);

// The eight corners and the centre of a box (the points CheckRigSeesActor projects).
std::vector<Vec3d> BoxCornersAndCenter(const AlignedBox3& box);

// Fraction of `points_in_world` that a camera sees: in front of it and projecting inside the image
// (distortion included, pixel centres in [-0.5, size - 0.5)).
double FractionInsideImage(const Camera& camera, const std::vector<Vec3d>& points_in_world);

// Checks that every camera of a rig sees the actor: at least `min_inside_fraction` (in (0, 1]) of
// the actor box's corners and centre project inside its image. Throws InputError naming `source`
// (the rig file or preset) and every camera that does not, with how much of the actor it sees.
void CheckRigSeesActor(const std::vector<Camera>& cameras, const AlignedBox3& actor_box_in_world,
                       const std::string& source, double min_inside_fraction = 0.75);

}  // namespace vbc
