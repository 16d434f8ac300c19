// What `vbc` commands do with their parsed options beyond calling a stage (kept out of main.cc,
// the one translation unit that includes CLI11).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/camera/camera.h"
#include "vbc/camera/camera_path.h"
#include "vbc/util/json_io.h"

namespace vbc {

// `--json`: `j` as indented JSON and a newline on stdout, else `text` as it is.
void PrintJsonOrText(bool json, const Json& j, const std::string& text);
// The same for a summary or report with ToJson() and ToText().
template <typename Summary>
void PrintSummary(bool json, const Summary& summary) {
  PrintJsonOrText(json, summary.ToJson(), summary.ToText());
}

// `vbc camera path --preset P`: the preset's path around `centre` (world, metres) at `radius`
// (dolly: its start distance), the camera at `height` above the floor, over `duration_s` (orbit:
// one turn), with `fov_deg`; the option structs give the rest. InputError for a keyframe preset.
CameraPath PresetCameraPath(const std::string& preset, const Vec3d& centre, double radius, double height,
                            double duration_s, double fov_deg, FixedPathOptions fixed, OrbitPathOptions orbit,
                            DollyPathOptions dolly);

// "WxH+X+Y" -> the rectangle; InputError naming `flag` otherwise.
cv::Rect ParseCrop(const std::string& text, const std::string& flag);

// `vbc camera info`: one line per camera, and the cameras as JSON.
std::string CamerasText(const std::vector<Camera>& cameras);
Json CamerasJson(const std::vector<Camera>& cameras);

}  // namespace vbc
