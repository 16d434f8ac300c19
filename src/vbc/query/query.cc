#include "vbc/query/query.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "vbc/camera/calibration_io.h"
#include "vbc/motion/joint_map.h"
#include "vbc/motion/motion_import.h"
#include "vbc/motion/resample.h"
#include "vbc/motion/retarget.h"
#include "vbc/util/exception.h"
#include "vbc/util/limits.h"

namespace vbc {
namespace fs = std::filesystem;

void Query::Check(const std::string& source) const {
  if (motion_file.empty()) throw InputError(source, "motion.file", "is empty");
  CheckFrameRate(source, "fps", fps);
  CheckImageSize(source, "width/height", width, height);
  if (!frames.empty()) ParseFrameRange(frames, source + ": motion.frames");
  if (camera) {
    camera->Check(source);
    if (camera->width != width || camera->height != height)
      throw InputError(source, "camera", fmt::format("is {}x{}, the query {}x{}", camera->width, camera->height, width, height));
    if (camera->HasDistortion())
      throw InputError(source, "camera", "has lens distortion: give it undistorted (targets are undistorted images)");
  }
}

Json Query::ToJson() const {
  Json j;
  j["format"] = "vbc-query";
  j["version"] = 1;
  j["motion"] = {{"file", motion_file.string()}, {"joint_map", joint_map_file.string()}, {"frames", frames}};
  j["fps"] = fps;
  j["width"] = width;
  j["height"] = height;
  j["camera_path"] = camera_path.ToJson();
  if (camera) j["camera"] = CameraToJson(*camera);
  j["provenance"] = provenance;
  return j;
}

Query Query::FromJson(const Json& json, const std::string& source) {
  if (!JsonStringIs(json, "format", "vbc-query")) {
    throw InputError(source, "", "not a vbc query (expected \"format\": \"vbc-query\")");
  }
  const int64_t version = json.contains("version") ? GetJsonInt(json, "version", source, 0, INT32_MAX) : 0;
  if (version > 1) throw InputError(source, "", fmt::format("query version {} is newer than this vbc (1)", version));
  Query q;
  const Json motion = GetJsonField<Json>(json, "motion", source);
  q.motion_file = GetJsonField<std::string>(motion, "file", source);
  q.joint_map_file = GetJsonFieldOr<std::string>(motion, "joint_map", "", source);
  q.frames = GetJsonFieldOr<std::string>(motion, "frames", "", source);
  q.fps = GetJsonNumber(json, "fps", source, kMinFrameRate, kMaxFrameRate);
  q.width = static_cast<int>(GetJsonInt(json, "width", source, 1, kMaxImageSide));
  q.height = static_cast<int>(GetJsonInt(json, "height", source, 1, kMaxImageSide));
  q.camera_path = CameraPath::FromJson(GetJsonField<Json>(json, "camera_path", source), source);
  if (json.contains("camera")) q.camera = CameraFromJson(json.at("camera"), source + ": camera", 0);
  q.provenance = json.value("provenance", Json::object());
  q.Check(source);
  return q;
}

Query ReadQuery(const fs::path& path) { return Query::FromJson(ReadJsonFile(path), path.string()); }

void WriteQuery(const fs::path& path, const Query& query) {
  query.Check(path.string());
  WriteJsonFile(path, query.ToJson());
}

namespace {

fs::path Resolve(const fs::path& p, const fs::path& base) {
  if (p.empty() || p.is_absolute() || base.empty()) return p;
  return base / p;
}

Motion RetargetedMotion(const fs::path& motion_file, const fs::path& joint_map_file, double fps,
                        const std::string& frames, const Actor& actor) {
  Motion source = ImportMotion(MotionImportOptions{}, motion_file);
  source = ResampleMotion(source, fps);
  RetargetOptions options;
  if (!joint_map_file.empty()) options.joint_map = ReadJointMap(joint_map_file);
  Motion motion = RetargetMotion(options, source, actor);
  if (!frames.empty()) motion = SelectFrames(motion, ParseFrameRange(frames, "--frames"));
  return motion;
}

}  // namespace

QueryEvaluation EvaluateQuery(const Query& query, const Actor& actor, const fs::path& base_dir) {
  query.Check("query");
  QueryEvaluation out;
  out.motion = RetargetedMotion(Resolve(query.motion_file, base_dir), Resolve(query.joint_map_file, base_dir),
                                query.fps, query.frames, actor);
  const int n = out.motion.num_frames();
  out.frames.resize(n);
  for (int i = 0; i < n; ++i) {
    QueryFrame& f = out.frames[i];
    f.index = i;
    f.time_s = i / query.fps;
    f.pose = out.motion.frames[i];
    if (query.camera) {
      f.camera = *query.camera;
    } else {
      f.camera = query.camera_path.CameraAt(f.time_s, query.width, query.height, fmt::format("target_{:06d}", i));
    }
  }
  out.camera_path_held = !query.camera && n > 0 && out.frames.back().time_s > query.camera_path.EndTime() + 1e-9 &&
                         query.camera_path.preset() != CameraPathPreset::kFixed;
  return out;
}

std::string ToString(QueryCameraPreset preset) {
  switch (preset) {
    case QueryCameraPreset::kOrbit: return "orbit";
    case QueryCameraPreset::kFixed: return "fixed";
    case QueryCameraPreset::kDolly: return "dolly";
  }
  return "orbit";
}

QueryCameraPreset QueryCameraPresetFromString(const std::string& name) {
  if (name == "orbit") return QueryCameraPreset::kOrbit;
  if (name == "fixed") return QueryCameraPreset::kFixed;
  if (name == "dolly") return QueryCameraPreset::kDolly;
  VBC_THROW_INPUT("--camera-path: '{}' is neither a preset (orbit, fixed, dolly) nor an existing file", name);
}

void QueryCreateOptions::Check() const {
  CheckFrameRate("", "--fps", fps);
  CheckImageSize("", "--size", width, height);
  if (!frames.empty()) ParseFrameRange(frames, "--frames");
  if (!(vertical_fov_deg > 1 && vertical_fov_deg < 179)) VBC_THROW_INPUT("fov {} must be in (1, 179)", vertical_fov_deg);
}

Query CreateQuery(const QueryCreateOptions& options, const Actor& actor, const fs::path& motion_file,
                  const std::string& preset_or_file) {
  options.Check();
  Query q;
  q.motion_file = fs::absolute(motion_file);
  q.joint_map_file = options.joint_map_file.empty() ? fs::path() : fs::absolute(options.joint_map_file);
  q.frames = options.frames;
  q.fps = options.fps;
  q.width = options.width;
  q.height = options.height;
  q.provenance = {{"actor", actor.name}, {"created_by", "vbc query create"}};

  if (fs::exists(preset_or_file) && fs::is_regular_file(preset_or_file)) {
    q.camera_path = ReadCameraPath(preset_or_file);
    q.provenance["camera_path_file"] = fs::absolute(preset_or_file).string();
    return q;
  }
  const QueryCameraPreset preset = QueryCameraPresetFromString(preset_or_file);
  q.provenance["camera_preset"] = ToString(preset);

  // Where the actor goes: the horizontal extent of all posed joints over the selected frames.
  const Motion motion = RetargetedMotion(q.motion_file, q.joint_map_file, q.fps, q.frames, actor);
  AlignedBox3 box;
  for (const Pose& pose : motion.frames) {
    for (const Rigid3d& t : ForwardKinematics(actor.skeleton, pose)) box.Extend(t.translation());
  }
  const AlignedBox3 mesh_box = BoundingBox(actor.mesh.positions);
  const double body_radius = 0.5 * std::max(mesh_box.Size().x(), mesh_box.Size().z()) + 0.15;
  const Vec3d c = box.Center();
  const double top = std::max(box.max.y(), mesh_box.max.y()) + 0.1;
  const Vec3d center(c.x(), 0.5 * top, c.z());
  const double half_extent = 0.5 * std::hypot(box.Size().x(), box.Size().z()) + body_radius;
  // Distance so that the extent (horizontally) and the full height (vertically) fit the view.
  const double aspect = static_cast<double>(q.width) / q.height;
  const double tan_v = std::tan(0.5 * options.vertical_fov_deg * M_PI / 180.0);
  const double fit_v = 0.5 * top * 1.15 / tan_v;
  const double fit_h = half_extent * 1.15 / (tan_v * aspect);
  const double distance = std::max({fit_v, fit_h + half_extent, 2.0});
  const double duration = std::max(motion.duration_s(), 1.0 / q.fps);

  switch (preset) {
    case QueryCameraPreset::kOrbit: {
      OrbitPathOptions orbit;
      orbit.center_in_world = center;
      orbit.radius_m = distance;
      orbit.height_m = options.camera_height_m - center.y();
      orbit.turns = options.orbit_turns;
      orbit.duration_s = duration;
      orbit.vertical_fov_deg = options.vertical_fov_deg;
      q.camera_path = CameraPath::Orbit(orbit);
      break;
    }
    case QueryCameraPreset::kFixed: {
      FixedPathOptions fixed;
      fixed.position_in_world = Vec3d(center.x(), options.camera_height_m, center.z() + distance);
      fixed.target_in_world = center;
      fixed.vertical_fov_deg = options.vertical_fov_deg;
      q.camera_path = CameraPath::Fixed(fixed);
      break;
    }
    case QueryCameraPreset::kDolly: {
      DollyPathOptions dolly;
      dolly.target_in_world = center;
      dolly.direction = Vec3d(0, (options.camera_height_m - center.y()) / distance, 1).normalized();
      dolly.start_distance_m = distance * 1.4;
      dolly.end_distance_m = distance;
      dolly.duration_s = duration;
      dolly.vertical_fov_deg = options.vertical_fov_deg;
      q.camera_path = CameraPath::Dolly(dolly);
      break;
    }
  }
  return q;
}

}  // namespace vbc
