#include "vbc/exe/commands_camera.h"

#include <filesystem>

#include "vbc/camera/calibration_io.h"
#include "vbc/exe/command_helpers.h"
#include "vbc/util/logging.h"

namespace vbc {
namespace fs = std::filesystem;

int CameraPathCommand(const CameraPathArgs& args) {
  const CameraPath path = PresetCameraPath(
      args.preset, Vec3d(args.center[0], args.center[1], args.center[2]), args.radius, args.height,
      args.duration, args.fov, args.fixed, args.orbit, args.dolly);
  WriteCameraPath(args.output, path);
  VBC_LOG_INFO("wrote {}", args.output);
  return 0;
}

int CameraConvertCommand(const CameraConvertArgs& args) {
  const std::vector<Camera> cameras = ReadCameras(args.input);
  if (fs::path(args.output).extension() == ".json") {
    WriteCamerasJson(args.output, cameras);
  } else {
    WriteCamerasEasyMocap(cameras, fs::path(args.output) / "intri.yml",
                          fs::path(args.output) / "extri.yml");
  }
  VBC_LOG_INFO("wrote {} camera(s) to {}", cameras.size(), args.output);
  return 0;
}

int CameraInfoCommand(const CameraInfoArgs& args) {
  const std::vector<Camera> cameras = ReadCameras(args.input);
  PrintJsonOrText(args.json, CamerasJson(cameras), CamerasText(cameras));
  return 0;
}

}  // namespace vbc
