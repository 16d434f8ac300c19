#include "vbc/studio/rig.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "vbc/camera/calibration_io.h"
#include "vbc/util/exception.h"
#include "vbc/util/strings.h"

namespace vbc {

namespace {

struct PresetInfo {
  RigPreset preset;
  const char* name;
  int num_cameras;
  int width, height;
  double fps;
};

const PresetInfo kPresets[] = {
    {RigPreset::kPaper12, "paper12", 12, 1296, 972, 45.0},
    {RigPreset::kSmall8, "small8", 8, 640, 480, 30.0},
};

const PresetInfo& Info(RigPreset preset) {
  for (const PresetInfo& info : kPresets) {
    if (info.preset == preset) return info;
  }
  throw LogicError(fmt::format("unknown RigPreset {}", static_cast<int>(preset)));
}

std::string PresetNames() {
  std::vector<std::string> names;
  for (const PresetInfo& info : kPresets) names.push_back(info.name);
  return JoinNames(names);
}

// Largest focal length (pixels) with which all `points` project inside a width x height image
// centred on the optical axis, for a camera with rotation/translation cam_from_world.
double FittingFocal(const Rigid3d& cam_from_world, const std::vector<Vec3d>& points, int width,
                    int height) {
  double max_x = 1e-9, max_y = 1e-9;
  for (const Vec3d& p : points) {
    const Vec3d q = cam_from_world * p;
    if (q.z() <= 1e-6) return 1e-3;  // the volume reaches behind the camera: no focal fits
    max_x = std::max(max_x, std::abs(q.x() / q.z()));
    max_y = std::max(max_y, std::abs(q.y() / q.z()));
  }
  return std::min(0.5 * width / max_x, 0.5 * height / max_y);
}

}  // namespace

std::string ToString(RigPreset preset) { return Info(preset).name; }

bool IsRigPresetName(const std::string& name) {
  for (const PresetInfo& info : kPresets) {
    if (name == info.name) return true;
  }
  return false;
}

RigPreset RigPresetFromString(const std::string& name) {
  for (const PresetInfo& info : kPresets) {
    if (name == info.name) return info.preset;
  }
  VBC_THROW_INPUT("unknown rig preset '{}' (expected {})", name, PresetNames());
}

void RigOptions::Check() const {
  if (!target_in_world.allFinite()) VBC_THROW_INPUT("rig target_in_world is not finite");
  if (!(radius_m > 0.5)) VBC_THROW_INPUT("rig radius_m = {} must be > 0.5", radius_m);
  if (!(low_height_m > 0)) VBC_THROW_INPUT("rig low_height_m = {} must be > 0", low_height_m);
  if (!(high_height_m > 0)) VBC_THROW_INPUT("rig high_height_m = {} must be > 0", high_height_m);
  if (!std::isfinite(azimuth_offset_deg))
    VBC_THROW_INPUT("rig azimuth_offset_deg = {} must be finite", azimuth_offset_deg);
  if (!(vertical_fov_deg == 0 || (vertical_fov_deg > 1 && vertical_fov_deg < 120)))
    VBC_THROW_INPUT("rig vertical_fov_deg = {} must be 0 (fit) or in (1, 120)", vertical_fov_deg);
  if (!(fit_height_m > 0)) VBC_THROW_INPUT("rig fit_height_m = {} must be > 0", fit_height_m);
  if (!(fit_radius_m > 0)) VBC_THROW_INPUT("rig fit_radius_m = {} must be > 0", fit_radius_m);
  if (!(fit_radius_m < radius_m))
    VBC_THROW_INPUT("rig fit_radius_m = {} must be < radius_m = {}", fit_radius_m, radius_m);
  if (!(fit_margin >= 0 && fit_margin < 1))
    VBC_THROW_INPUT("rig fit_margin = {} must be in [0, 1)", fit_margin);
}

std::vector<Camera> MakeRig(RigPreset preset, const RigOptions& options) {
  options.Check();
  const PresetInfo& info = Info(preset);
  const Vec3d& target = options.target_in_world;

  // Cameras on a circle around the target, alternating between the two rings: consecutive
  // azimuths differ by 360 / n degrees, so each ring holds n / 2 cameras at interleaved azimuths.
  std::vector<Camera> cameras;
  for (int i = 0; i < info.num_cameras; ++i) {
    const double azimuth = (options.azimuth_offset_deg + 360.0 * i / info.num_cameras) * M_PI / 180;
    const double height = i % 2 == 0 ? options.low_height_m : options.high_height_m;
    const Vec3d eye(target.x() + options.radius_m * std::sin(azimuth), height,
                    target.z() + options.radius_m * std::cos(azimuth));
    cameras.push_back(LookAtCamera(fmt::format("cam{:02d}", i), eye, target, Vec3d::UnitY(),
                                   options.vertical_fov_deg > 0 ? options.vertical_fov_deg : 45,
                                   info.width, info.height));
  }
  if (options.vertical_fov_deg > 0) return cameras;

  // Fit the capture volume: the shared focal length is the smallest of the cameras' largest.
  std::vector<Vec3d> volume;
  const int kRingSamples = 48;
  for (int k = 0; k < kRingSamples; ++k) {
    const double a = 2 * M_PI * k / kRingSamples;
    for (double y : {0.0, options.fit_height_m}) {
      volume.emplace_back(target.x() + options.fit_radius_m * std::sin(a), y,
                          target.z() + options.fit_radius_m * std::cos(a));
    }
  }
  double focal = 1e30;
  for (const Camera& camera : cameras) {
    focal = std::min(focal, FittingFocal(camera.cam_from_world, volume, info.width, info.height));
  }
  focal /= 1 + options.fit_margin;
  if (focal < 0.1 * info.height) {
    VBC_THROW_INPUT("rig {}: the capture volume ({} m tall, {} m radius) does not fit cameras at "
                    "radius {} m and heights {} / {} m",
                    info.name, options.fit_height_m, options.fit_radius_m, options.radius_m,
                    options.low_height_m, options.high_height_m);
  }
  for (Camera& camera : cameras) camera.fx = camera.fy = focal;
  return cameras;
}

double RigFps(RigPreset preset) { return Info(preset).fps; }

std::vector<Camera> LoadRig(const std::string& name_or_file) {
  if (IsRigPresetName(name_or_file)) return MakeRig(RigPresetFromString(name_or_file));
  if (!std::filesystem::exists(name_or_file)) {
    throw InputError(name_or_file, "",
                     fmt::format("no such rig: expected a preset ({}), a cameras .json file, an "
                                 "EasyMocap folder (intri.yml + extri.yml) or an intri.yml file",
                                 PresetNames()));
  }
  std::vector<Camera> cameras = ReadCameras(name_or_file);
  if (cameras.empty()) throw InputError(name_or_file, "", "the rig has no cameras");
  return cameras;
}

std::vector<Vec3d> BoxCornersAndCenter(const AlignedBox3& box) {
  std::vector<Vec3d> points;
  for (int k = 0; k < 8; ++k) {
    points.emplace_back(k & 1 ? box.max.x() : box.min.x(), k & 2 ? box.max.y() : box.min.y(),
                        k & 4 ? box.max.z() : box.min.z());
  }
  points.push_back(box.Center());
  return points;
}

double FractionInsideImage(const Camera& camera, const std::vector<Vec3d>& points_in_world) {
  if (points_in_world.empty()) return 0;
  int inside = 0;
  for (const Vec3d& p : points_in_world) {
    Vec2d pixel;
    if (!camera.Project(p, &pixel)) continue;
    inside += pixel.x() >= -0.5 && pixel.x() < camera.width - 0.5 && pixel.y() >= -0.5 &&
              pixel.y() < camera.height - 0.5;
  }
  return static_cast<double>(inside) / points_in_world.size();
}

void CheckRigSeesActor(const std::vector<Camera>& cameras, const AlignedBox3& actor_box_in_world,
                       const std::string& source, double min_inside_fraction) {
  if (!(min_inside_fraction > 0 && min_inside_fraction <= 1))
    throw LogicError(fmt::format("min_inside_fraction = {} must be in (0, 1]", min_inside_fraction));
  if (actor_box_in_world.Empty()) throw LogicError("CheckRigSeesActor: empty actor box");
  if (cameras.empty()) throw InputError(source, "", "the rig has no cameras");
  const std::vector<Vec3d> points = BoxCornersAndCenter(actor_box_in_world);
  std::vector<std::string> blind;
  for (const Camera& camera : cameras) {
    const double fraction = FractionInsideImage(camera, points);
    if (fraction + 1e-12 < min_inside_fraction) {
      blind.push_back(fmt::format("'{}' ({} of {} box corners and centre inside the image)",
                                  camera.name, static_cast<int>(std::lround(fraction * points.size())),
                                  points.size()));
    }
  }
  if (!blind.empty()) {
    const Vec3d c = actor_box_in_world.Center();
    throw InputError(source, "",
                     fmt::format("{} of {} cameras do not see the actor (box centre ({:.2f}, "
                                 "{:.2f}, {:.2f}) m, {:.0f}% of its corners and centre required): {}",
                                 blind.size(), cameras.size(), c.x(), c.y(), c.z(),
                                 100 * min_inside_fraction, JoinNames(blind)));
  }
}

}  // namespace vbc
