#include "vbc/camera/camera_path.h"

#include <algorithm>
#include <cmath>

#include "vbc/util/strings.h"

namespace vbc {

namespace {

constexpr double kMinFovDeg = 1.0;
constexpr double kMaxFovDeg = 179.0;

const std::vector<std::pair<CameraPathPreset, std::string>>& PresetNames() {
  static const std::vector<std::pair<CameraPathPreset, std::string>> names = {
      {CameraPathPreset::kKeyframes, "keyframes"},
      {CameraPathPreset::kFixed, "fixed"},
      {CameraPathPreset::kOrbit, "orbit"},
      {CameraPathPreset::kDolly, "dolly"}};
  return names;
}

void CheckFov(double fov_deg, const std::string& source, const std::string& where) {
  if (!(fov_deg > kMinFovDeg && fov_deg < kMaxFovDeg))
    throw InputError(
        source, where,
        fmt::format("vertical_fov_deg = {} must be in ({}, {})", fov_deg, kMinFovDeg, kMaxFovDeg));
}

void CheckFinite(const Vec3d& v, const std::string& source, const std::string& where,
                 const std::string& field) {
  if (!v.allFinite())
    throw InputError(source, where,
                     fmt::format("{} = ({}, {}, {}) is not finite", field, v.x(), v.y(), v.z()));
}

void CheckPositive(double v, const std::string& source, const std::string& field) {
  if (!(v > 0) || !std::isfinite(v))
    throw InputError(source, field, fmt::format("{} must be finite and > 0", v));
}

// Hermite basis on s in [0, 1] for a segment of length h with end values a, b and tangents ma, mb.
template <typename T>
T Hermite(const T& a, const T& ma, const T& b, const T& mb, double h, double s) {
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * a + (s3 - 2 * s2 + s) * h * ma + (-2 * s3 + 3 * s2) * b +
         (s3 - s2) * h * mb;
}

// Catmull-Rom tangents with knots at `times`; zero at both ends (the path starts and ends at rest).
template <typename T>
std::vector<T> CatmullRomTangents(const std::vector<double>& times, const std::vector<T>& values,
                                  const T& zero) {
  const size_t n = values.size();
  std::vector<T> tangents(n, zero);
  for (size_t i = 1; i + 1 < n; ++i) {
    const double h0 = times[i] - times[i - 1], h1 = times[i + 1] - times[i];
    const T d0 = (values[i] - values[i - 1]) / h0;
    const T d1 = (values[i + 1] - values[i]) / h1;
    tangents[i] = (h1 * d0 + h0 * d1) / (h0 + h1);
  }
  return tangents;
}

// ---- JSON helpers ------------------------------------------------------------------------------

void CheckKeys(const Json& object, const std::vector<std::string>& allowed,
               const std::string& source, const std::string& where) {
  if (!object.is_object()) throw InputError(source, where, "expected a JSON object");
  for (const auto& [key, value] : object.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      throw InputError(source, where,
                       fmt::format("unknown field '{}'; accepted: {}", key, JoinNames(allowed)));
  }
}

double ReadNumber(const Json& object, const std::string& key, double default_value,
                  const std::string& source, const std::string& where) {
  if (!object.contains(key)) return default_value;
  const Json& v = object.at(key);
  if (!v.is_number())
    throw InputError(source, where,
                     fmt::format("field '{}' holds {}, expected a number", key, v.dump()));
  return v.get<double>();
}

Vec3d ReadVec3(const Json& object, const std::string& key, const Vec3d& default_value,
               const std::string& source, const std::string& where) {
  if (!object.contains(key)) return default_value;
  const Json& v = object.at(key);
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    throw InputError(source, where,
                     fmt::format("field '{}' holds {}, expected [x, y, z]", key, v.dump()));
  return Vec3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
}

Json Vec3ToJson(const Vec3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

void RequireKey(const Json& object, const std::string& key, const std::string& source,
                const std::string& where) {
  if (!object.contains(key)) throw InputError(source, where, "missing field '" + key + "'");
}

}  // namespace

std::string ToString(CameraPathPreset preset) {
  for (const auto& [value, name] : PresetNames())
    if (value == preset) return name;
  return "unknown";
}

CameraPathPreset CameraPathPresetFromString(std::string_view name, const std::string& source) {
  const std::string lower = ToLower(Trim(name));
  std::vector<std::string> accepted;
  for (const auto& [value, preset_name] : PresetNames()) {
    if (preset_name == lower) return value;
    accepted.push_back(preset_name);
  }
  throw InputError(
      source, "",
      fmt::format("unknown camera path preset '{}'; accepted: {}", name, JoinNames(accepted)));
}

void FixedPathOptions::Check() const {
  const std::string source = "FixedPathOptions";
  CheckFinite(position_in_world, source, "position_in_world", "position");
  CheckFinite(target_in_world, source, "target_in_world", "target");
  if ((position_in_world - target_in_world).norm() < 1e-9)
    throw InputError(source, "target_in_world", "equals position_in_world");
  CheckFov(vertical_fov_deg, source, "vertical_fov_deg");
}

void OrbitPathOptions::Check() const {
  const std::string source = "OrbitPathOptions";
  CheckFinite(center_in_world, source, "center_in_world", "center");
  CheckPositive(radius_m, source, "radius_m");
  if (!std::isfinite(height_m)) throw InputError(source, "height_m", "is not finite");
  if (!std::isfinite(turns) || turns == 0)
    throw InputError(source, "turns", fmt::format("{} must be finite and non-zero", turns));
  CheckPositive(duration_s, source, "duration_s");
  if (!std::isfinite(start_angle_deg)) throw InputError(source, "start_angle_deg", "is not finite");
  CheckFov(vertical_fov_deg, source, "vertical_fov_deg");
}

void DollyPathOptions::Check() const {
  const std::string source = "DollyPathOptions";
  CheckFinite(target_in_world, source, "target_in_world", "target");
  CheckFinite(direction, source, "direction", "direction");
  if (direction.norm() < 1e-9) throw InputError(source, "direction", "is zero");
  CheckPositive(start_distance_m, source, "start_distance_m");
  CheckPositive(end_distance_m, source, "end_distance_m");
  CheckPositive(duration_s, source, "duration_s");
  CheckFov(vertical_fov_deg, source, "vertical_fov_deg");
}

// ---- Construction ------------------------------------------------------------------------------

CameraPath CameraPath::FromKeyframes(std::vector<CameraKeyframe> keyframes,
                                     const std::string& source) {
  if (keyframes.empty()) throw InputError(source, "", "a camera path needs at least one keyframe");
  for (size_t i = 0; i < keyframes.size(); ++i) {
    const CameraKeyframe& k = keyframes[i];
    const std::string where = fmt::format("keyframe {}", i);
    if (!std::isfinite(k.time_s)) throw InputError(source, where, "time_s is not finite");
    if (i > 0 && !(k.time_s > keyframes[i - 1].time_s))
      throw InputError(source, where,
                       fmt::format("time_s = {} does not increase (previous keyframe: {})",
                                   k.time_s, keyframes[i - 1].time_s));
    CheckFinite(k.position_in_world, source, where, "position");
    CheckFinite(k.target_in_world, source, where, "target");
    if ((k.position_in_world - k.target_in_world).norm() < 1e-9)
      throw InputError(source, where, "position equals target (no viewing direction)");
    CheckFov(k.vertical_fov_deg, source, where);
  }

  CameraPath path;
  path.keyframes_ = std::move(keyframes);
  std::vector<double> times, fovs;
  std::vector<Vec3d> positions, targets;
  for (const CameraKeyframe& k : path.keyframes_) {
    times.push_back(k.time_s);
    positions.push_back(k.position_in_world);
    targets.push_back(k.target_in_world);
    fovs.push_back(k.vertical_fov_deg);
  }
  path.position_tangents_ = CatmullRomTangents<Vec3d>(times, positions, Vec3d::Zero());
  path.target_tangents_ = CatmullRomTangents<Vec3d>(times, targets, Vec3d::Zero());
  path.fov_tangents_ = CatmullRomTangents<double>(times, fovs, 0.0);
  // Fritsch-Carlson limiting: zero at local extrema, at most 3x either neighbouring slope, so
  // each segment is monotone and the fov stays between its keyframe values.
  for (size_t i = 1; i + 1 < fovs.size(); ++i) {
    const double d0 = (fovs[i] - fovs[i - 1]) / (times[i] - times[i - 1]);
    const double d1 = (fovs[i + 1] - fovs[i]) / (times[i + 1] - times[i]);
    double& m = path.fov_tangents_[i];
    if (d0 * d1 <= 0) {
      m = 0;
    } else {
      const double limit = 3 * std::min(std::abs(d0), std::abs(d1));
      m = std::clamp(m, -limit, limit);
    }
  }
  return path;
}

CameraPath CameraPath::Fixed(const FixedPathOptions& options) {
  options.Check();
  CameraKeyframe k;
  k.time_s = 0;
  k.position_in_world = options.position_in_world;
  k.target_in_world = options.target_in_world;
  k.vertical_fov_deg = options.vertical_fov_deg;
  CameraPath path = FromKeyframes({k}, "FixedPathOptions");
  path.preset_ = CameraPathPreset::kFixed;
  path.fixed_ = options;
  return path;
}

CameraPath CameraPath::Orbit(const OrbitPathOptions& options) {
  options.Check();
  CameraPath path;
  path.preset_ = CameraPathPreset::kOrbit;
  path.orbit_ = options;
  return path;
}

CameraPath CameraPath::Dolly(const DollyPathOptions& options) {
  options.Check();
  const Vec3d direction = options.direction.normalized();
  CameraKeyframe start, end;
  start.time_s = 0;
  start.position_in_world = options.target_in_world + options.start_distance_m * direction;
  end.time_s = options.duration_s;
  end.position_in_world = options.target_in_world + options.end_distance_m * direction;
  start.target_in_world = end.target_in_world = options.target_in_world;
  start.vertical_fov_deg = end.vertical_fov_deg = options.vertical_fov_deg;
  CameraPath path = FromKeyframes({start, end}, "DollyPathOptions");
  path.preset_ = CameraPathPreset::kDolly;
  path.dolly_ = options;
  return path;
}

// ---- Evaluation --------------------------------------------------------------------------------

double CameraPath::StartTime() const {
  return preset_ == CameraPathPreset::kOrbit ? 0.0 : keyframes_.front().time_s;
}

double CameraPath::EndTime() const {
  return preset_ == CameraPathPreset::kOrbit ? orbit_.duration_s : keyframes_.back().time_s;
}

CameraKeyframe CameraPath::Evaluate(double time_s) const {
  const double t = std::clamp(time_s, StartTime(), EndTime());
  CameraKeyframe pose;
  pose.time_s = t;

  // Orbit: closed form on the circle.
  if (preset_ == CameraPathPreset::kOrbit) {
    const double angle =
        orbit_.start_angle_deg * M_PI / 180.0 + 2 * M_PI * orbit_.turns * t / orbit_.duration_s;
    pose.position_in_world =
        orbit_.center_in_world + Vec3d(orbit_.radius_m * std::sin(angle), orbit_.height_m,
                                       orbit_.radius_m * std::cos(angle));
    pose.target_in_world = orbit_.center_in_world;
    pose.vertical_fov_deg = orbit_.vertical_fov_deg;
    return pose;
  }

  // Keyframes: find the segment [k, k + 1] holding t and evaluate the Hermite pieces.
  if (keyframes_.size() == 1) {
    pose = keyframes_.front();
    pose.time_s = t;
    return pose;
  }
  const auto upper =
      std::upper_bound(keyframes_.begin(), keyframes_.end(), t,
                       [](double value, const CameraKeyframe& k) { return value < k.time_s; });
  const size_t k = std::min<size_t>(std::max<ptrdiff_t>(upper - keyframes_.begin(), 1) - 1,
                                    keyframes_.size() - 2);
  const CameraKeyframe& a = keyframes_[k];
  const CameraKeyframe& b = keyframes_[k + 1];
  const double h = b.time_s - a.time_s;
  const double s = (t - a.time_s) / h;
  pose.position_in_world = Hermite<Vec3d>(a.position_in_world, position_tangents_[k],
                                          b.position_in_world, position_tangents_[k + 1], h, s);
  pose.target_in_world = Hermite<Vec3d>(a.target_in_world, target_tangents_[k], b.target_in_world,
                                        target_tangents_[k + 1], h, s);
  pose.vertical_fov_deg = Hermite<double>(a.vertical_fov_deg, fov_tangents_[k], b.vertical_fov_deg,
                                          fov_tangents_[k + 1], h, s);
  return pose;
}

Camera CameraPath::CameraAt(double time_s, int width, int height, const std::string& name) const {
  if (width <= 0 || height <= 0)
    throw InputError("camera path", name,
                     fmt::format("image size {}x{} is not positive", width, height));
  const CameraKeyframe pose = Evaluate(time_s);
  if ((pose.position_in_world - pose.target_in_world).norm() < 1e-9)
    throw InputError("camera path", fmt::format("time {} s", pose.time_s),
                     "the interpolated position meets the target (no viewing direction)");
  return LookAtCamera(name, pose.position_in_world, pose.target_in_world, Vec3d::UnitY(),
                      pose.vertical_fov_deg, width, height);
}

// ---- JSON --------------------------------------------------------------------------------------

Json CameraPath::ToJson() const {
  Json json;
  json["type"] = ToString(preset_);
  switch (preset_) {
    case CameraPathPreset::kKeyframes: {
      Json list = Json::array();
      for (const CameraKeyframe& k : keyframes_) {
        list.push_back({{"time_s", k.time_s},
                        {"position", Vec3ToJson(k.position_in_world)},
                        {"target", Vec3ToJson(k.target_in_world)},
                        {"vertical_fov_deg", k.vertical_fov_deg}});
      }
      json["keyframes"] = list;
      break;
    }
    case CameraPathPreset::kFixed:
      json["fixed"] = {{"position", Vec3ToJson(fixed_.position_in_world)},
                       {"target", Vec3ToJson(fixed_.target_in_world)},
                       {"vertical_fov_deg", fixed_.vertical_fov_deg}};
      break;
    case CameraPathPreset::kOrbit:
      json["orbit"] = {{"center", Vec3ToJson(orbit_.center_in_world)},
                       {"radius_m", orbit_.radius_m},
                       {"height_m", orbit_.height_m},
                       {"turns", orbit_.turns},
                       {"duration_s", orbit_.duration_s},
                       {"start_angle_deg", orbit_.start_angle_deg},
                       {"vertical_fov_deg", orbit_.vertical_fov_deg}};
      break;
    case CameraPathPreset::kDolly:
      json["dolly"] = {{"target", Vec3ToJson(dolly_.target_in_world)},
                       {"direction", Vec3ToJson(dolly_.direction)},
                       {"start_distance_m", dolly_.start_distance_m},
                       {"end_distance_m", dolly_.end_distance_m},
                       {"duration_s", dolly_.duration_s},
                       {"vertical_fov_deg", dolly_.vertical_fov_deg}};
      break;
  }
  return json;
}

CameraPath CameraPath::FromJson(const Json& json, const std::string& source) {
  if (!json.is_object() || !json.contains("type") || !json.at("type").is_string())
    throw InputError(source, "", "expected an object with a string field 'type'");
  const CameraPathPreset preset =
      CameraPathPresetFromString(json.at("type").get<std::string>(), source + ": field 'type'");
  const std::string key = ToString(preset);
  CheckKeys(json, {"type", key}, source, "");
  RequireKey(json, key, source, "");
  const Json& body = json.at(key);
  const std::string where = "'" + key + "'";

  // Wraps option checks so the message names the file.
  const auto checked = [&](const auto& make) {
    try {
      return make();
    } catch (const InputError& e) {
      throw InputError(source, where, e.what());
    }
  };

  switch (preset) {
    case CameraPathPreset::kKeyframes: {
      if (!body.is_array()) throw InputError(source, where, "expected an array of keyframes");
      std::vector<CameraKeyframe> keyframes;
      for (size_t i = 0; i < body.size(); ++i) {
        const std::string kwhere = fmt::format("keyframes[{}]", i);
        const Json& item = body[i];
        CheckKeys(item, {"time_s", "position", "target", "vertical_fov_deg"}, source, kwhere);
        for (const char* required : {"time_s", "position", "target"})
          RequireKey(item, required, source, kwhere);
        CameraKeyframe k;
        k.time_s = ReadNumber(item, "time_s", 0, source, kwhere);
        k.position_in_world = ReadVec3(item, "position", k.position_in_world, source, kwhere);
        k.target_in_world = ReadVec3(item, "target", k.target_in_world, source, kwhere);
        k.vertical_fov_deg =
            ReadNumber(item, "vertical_fov_deg", k.vertical_fov_deg, source, kwhere);
        keyframes.push_back(k);
      }
      return FromKeyframes(std::move(keyframes), source);
    }
    case CameraPathPreset::kFixed: {
      CheckKeys(body, {"position", "target", "vertical_fov_deg"}, source, where);
      FixedPathOptions o;
      o.position_in_world = ReadVec3(body, "position", o.position_in_world, source, where);
      o.target_in_world = ReadVec3(body, "target", o.target_in_world, source, where);
      o.vertical_fov_deg = ReadNumber(body, "vertical_fov_deg", o.vertical_fov_deg, source, where);
      return checked([&] { return Fixed(o); });
    }
    case CameraPathPreset::kOrbit: {
      CheckKeys(body,
                {"center", "radius_m", "height_m", "turns", "duration_s", "start_angle_deg",
                 "vertical_fov_deg"},
                source, where);
      OrbitPathOptions o;
      o.center_in_world = ReadVec3(body, "center", o.center_in_world, source, where);
      o.radius_m = ReadNumber(body, "radius_m", o.radius_m, source, where);
      o.height_m = ReadNumber(body, "height_m", o.height_m, source, where);
      o.turns = ReadNumber(body, "turns", o.turns, source, where);
      o.duration_s = ReadNumber(body, "duration_s", o.duration_s, source, where);
      o.start_angle_deg = ReadNumber(body, "start_angle_deg", o.start_angle_deg, source, where);
      o.vertical_fov_deg = ReadNumber(body, "vertical_fov_deg", o.vertical_fov_deg, source, where);
      return checked([&] { return Orbit(o); });
    }
    case CameraPathPreset::kDolly: {
      CheckKeys(body,
                {"target", "direction", "start_distance_m", "end_distance_m", "duration_s",
                 "vertical_fov_deg"},
                source, where);
      DollyPathOptions o;
      o.target_in_world = ReadVec3(body, "target", o.target_in_world, source, where);
      o.direction = ReadVec3(body, "direction", o.direction, source, where);
      o.start_distance_m = ReadNumber(body, "start_distance_m", o.start_distance_m, source, where);
      o.end_distance_m = ReadNumber(body, "end_distance_m", o.end_distance_m, source, where);
      o.duration_s = ReadNumber(body, "duration_s", o.duration_s, source, where);
      o.vertical_fov_deg = ReadNumber(body, "vertical_fov_deg", o.vertical_fov_deg, source, where);
      return checked([&] { return Dolly(o); });
    }
  }
  throw InputError(source, "", "unhandled camera path type");
}

CameraPath ReadCameraPath(const std::filesystem::path& path) {
  return CameraPath::FromJson(ReadJsonFile(path), path.string());
}

void WriteCameraPath(const std::filesystem::path& path, const CameraPath& camera_path) {
  WriteJsonFile(path, camera_path.ToJson());
}

}  // namespace vbc
