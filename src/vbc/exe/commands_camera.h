// `vbc camera path|convert|info`: what each command does with its parsed options (main.cc
// declares the options; CLI11 stays there).
#pragma once

#include <string>
#include <vector>

#include "vbc/camera/camera_path.h"

namespace vbc {

struct CameraPathArgs {
  std::string preset = "orbit";                                 // --preset: fixed, orbit or dolly
  std::vector<double> center = {0, 1.0, 0};                     // --center x y z, metres
  double radius = 3.5, height = 1.4, duration = 4.0, fov = 40;  // metres, metres, seconds, degrees
  FixedPathOptions fixed;
  OrbitPathOptions orbit;
  DollyPathOptions dolly;
  std::string output;  // -o: the camera path (.json)
};
int CameraPathCommand(const CameraPathArgs& args);

struct CameraConvertArgs {
  std::string input;   // cameras.json, intri.yml or a folder
  std::string output;  // cameras.json, or a folder for intri.yml + extri.yml
};
int CameraConvertCommand(const CameraConvertArgs& args);

struct CameraInfoArgs {
  std::string input;  // cameras.json, intri.yml or a folder
  bool json = false;
};
int CameraInfoCommand(const CameraInfoArgs& args);

}  // namespace vbc
