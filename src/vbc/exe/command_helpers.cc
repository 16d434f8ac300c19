#include "vbc/exe/command_helpers.h"

#include <iostream>
#include <sstream>

#include <fmt/format.h>

#include "vbc/camera/calibration_io.h"
#include "vbc/util/exception.h"

namespace vbc {

void PrintJsonOrText(bool json, const Json& j, const std::string& text) {
  if (json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << text;
  }
}

CameraPath PresetCameraPath(const std::string& preset, const Vec3d& centre, double radius, double height,
                            double duration_s, double fov_deg, FixedPathOptions fixed, OrbitPathOptions orbit,
                            DollyPathOptions dolly) {
  switch (CameraPathPresetFromString(preset, "--preset")) {
    case CameraPathPreset::kFixed:
      fixed.position_in_world = centre + Vec3d(0, height - centre.y(), radius);
      fixed.target_in_world = centre;
      fixed.vertical_fov_deg = fov_deg;
      return CameraPath::Fixed(fixed);
    case CameraPathPreset::kOrbit:
      orbit.center_in_world = centre;
      orbit.radius_m = radius;
      orbit.height_m = height - centre.y();
      orbit.duration_s = duration_s;
      orbit.vertical_fov_deg = fov_deg;
      return CameraPath::Orbit(orbit);
    case CameraPathPreset::kDolly:
      dolly.target_in_world = centre;
      dolly.start_distance_m = radius;
      dolly.duration_s = duration_s;
      dolly.vertical_fov_deg = fov_deg;
      return CameraPath::Dolly(dolly);
    default:
      throw InputError("--preset: keyframe paths are written by hand (see docs); use fixed, orbit or dolly");
  }
}

cv::Rect ParseCrop(const std::string& text, const std::string& flag) {
  int w = 0, h = 0, x = 0, y = 0;
  char c1 = 0, c2 = 0, c3 = 0;
  std::istringstream crop(text);
  if (!(crop >> w >> c1 >> h >> c2 >> x >> c3 >> y) || c1 != 'x' || c2 != '+' || c3 != '+' || w <= 0 || h <= 0 ||
      x < 0 || y < 0)
    throw InputError(flag + " '" + text + "': expected WxH+X+Y, e.g. 320x400+160+40");
  return cv::Rect(x, y, w, h);
}

std::string CamerasText(const std::vector<Camera>& cameras) {
  std::string text;
  for (const Camera& cam : cameras) {
    const Vec3d c = cam.CenterInWorld();
    text += fmt::format("{:<12} {}x{}  f=({:.1f}, {:.1f})  c=({:.1f}, {:.1f})  centre=({:.3f}, {:.3f}, {:.3f})\n",
                        cam.name, cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy, c.x(), c.y(), c.z());
  }
  return text;
}

Json CamerasJson(const std::vector<Camera>& cameras) {
  Json j = Json::array();
  for (const Camera& cam : cameras) j.push_back(CameraToJson(cam));
  return j;
}

}  // namespace vbc
