#include "vbc/camera/calibration_io.h"

#include <algorithm>

#include <cmath>
#include <opencv2/core.hpp>
#include <set>

#include "vbc/camera/opencv_yaml.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/logging.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

std::string CameraPlace(const std::string& name) { return "camera '" + name + "'"; }

// Throws when two cameras share a name or a name is empty.
void CheckNames(const std::vector<Camera>& cameras, const std::string& source) {
  std::set<std::string> seen;
  for (size_t i = 0; i < cameras.size(); ++i) {
    if (cameras[i].name.empty())
      throw InputError(source, fmt::format("camera {}", i), "camera name is empty");
    if (!seen.insert(cameras[i].name).second)
      throw InputError(source, CameraPlace(cameras[i].name), "camera name appears twice");
  }
}

// ---- JSON helpers ------------------------------------------------------------------------------

// Reads object[key] as an array of exactly `size` finite numbers.
std::vector<double> GetNumbers(const Json& object, const std::string& key, size_t size,
                               const std::string& source, const std::string& where) {
  if (!object.contains(key)) throw InputError(source, where, "missing field '" + key + "'");
  const Json& array = object.at(key);
  if (!array.is_array() || array.size() != size) {
    throw InputError(
        source, where,
        fmt::format("field '{}' must be an array of {} numbers, got {}", key, size, array.dump()));
  }
  std::vector<double> values;
  for (const Json& v : array) {
    if (!v.is_number())
      throw InputError(source, where,
                       fmt::format("field '{}' holds {}, expected a number", key, v.dump()));
    values.push_back(v.get<double>());
    if (!std::isfinite(values.back()))
      throw InputError(source, where, fmt::format("field '{}' is not finite", key));
  }
  return values;
}

double GetNumber(const Json& object, const std::string& key, const std::string& source,
                 const std::string& where) {
  if (!object.contains(key)) throw InputError(source, where, "missing field '" + key + "'");
  const Json& v = object.at(key);
  if (!v.is_number())
    throw InputError(source, where,
                     fmt::format("field '{}' holds {}, expected a number", key, v.dump()));
  return v.get<double>();
}

int GetInt(const Json& object, const std::string& key, const std::string& source,
           const std::string& where) {
  const double v = GetNumber(object, key, source, where);
  if (v != std::round(v) || std::abs(v) > 1e9)
    throw InputError(source, where, fmt::format("field '{}' = {} is not an integer", key, v));
  return static_cast<int>(v);
}

// ---- YAML helpers ------------------------------------------------------------------------------

// The place of a value in error messages: the camera and the value's line.
std::string ValuePlace(const std::string& where, const YamlValue& value) {
  return fmt::format("{} (line {})", where, value.line);
}

// The most values a calibration matrix or vector may hold (K is 9, a distortion at most 14).
constexpr int64_t kMaxCalibrationMatrixElements = 64;

// Reads a value as a CV_64F matrix: an !!opencv-matrix, a list of numbers (N x 1) or a number.
// Returns an empty matrix when the value is absent.
cv::Mat ReadMatrix(const YamlValue* value, const std::string& source, const std::string& camera,
                   const std::string& key) {
  cv::Mat m;
  if (value == nullptr) return m;
  const std::string where = ValuePlace(camera, *value);
  switch (value->kind) {
    case YamlValue::Kind::kScalar:
      if (!value->scalar.IsNumber())
        throw InputError(source, where, "'" + key + "' is not a matrix or number");
      m = cv::Mat(1, 1, CV_64F, cv::Scalar(value->scalar.number));
      break;
    case YamlValue::Kind::kList:
      if (value->list.empty() ||
          static_cast<int64_t>(value->list.size()) > kMaxCalibrationMatrixElements)
        throw InputError(source, where,
                         fmt::format("'{}' is a list of {} values: 1 to {} expected", key,
                                     value->list.size(), kMaxCalibrationMatrixElements));
      m = cv::Mat(static_cast<int>(value->list.size()), 1, CV_64F);
      for (size_t i = 0; i < value->list.size(); ++i) {
        if (!value->list[i].IsNumber())
          throw InputError(source, where, "'" + key + "' holds a non-number in its sequence");
        m.at<double>(static_cast<int>(i)) = value->list[i].number;
      }
      break;
    case YamlValue::Kind::kMatrix: {
      const YamlMatrix& matrix = value->matrix;  // the reader checked rows x cols = data count
      const int64_t count = int64_t{matrix.rows} * matrix.cols;
      if (matrix.rows < 1 || matrix.cols < 1 || count > kMaxCalibrationMatrixElements)
        throw InputError(source, where,
                         fmt::format("'{}' is a {}x{} opencv-matrix: 1 to {} values expected", key,
                                     matrix.rows, matrix.cols, kMaxCalibrationMatrixElements));
      m = cv::Mat(matrix.rows, matrix.cols, CV_64F);
      for (int64_t i = 0; i < count; ++i) m.at<double>(static_cast<int>(i)) = matrix.data[i];
      break;
    }
  }
  for (int i = 0; i < m.rows; ++i)
    for (int j = 0; j < m.cols; ++j)
      if (!std::isfinite(m.at<double>(i, j)))
        throw InputError(source, where, "'" + key + "' contains NaN or infinity");
  return m;
}

std::string Shape(const cv::Mat& m) { return fmt::format("{}x{}", m.rows, m.cols); }

// A vector given as 1xN or Nx1, N in `sizes`; empty result when absent.
std::vector<double> ReadVector(const YamlValue* value, const std::vector<int>& sizes,
                               const std::string& source, const std::string& where,
                               const std::string& key) {
  const cv::Mat m = ReadMatrix(value, source, where, key);
  if (m.empty()) return {};
  const int n = static_cast<int>(m.total());
  bool size_ok = false;
  for (int s : sizes) size_ok |= (n == s);
  if ((m.rows != 1 && m.cols != 1) || !size_ok) {
    std::vector<std::string> accepted;
    for (int s : sizes) accepted.push_back(fmt::format("1x{0} or {0}x1", s));
    throw InputError(
        source, ValuePlace(where, *value),
        fmt::format("'{}' has shape {}, expected {}", key, Shape(m), JoinNames(accepted, ", ")));
  }
  std::vector<double> v(n);
  for (int i = 0; i < n; ++i) v[i] = m.at<double>(i);
  return v;
}

Mat3d ToMat3d(const cv::Mat& m) {
  Mat3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m.at<double>(i, j);
  return r;
}

cv::Mat ToCvMat(const Mat3d& r) {
  cv::Mat m(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m.at<double>(i, j) = r(i, j);
  return m;
}

// Rodrigues conversions through Eigen's angle-axis (via quaternions), exact to ~1e-15 also near
// 180 degrees, where cv::Rodrigues loses up to ~3e-5.
Mat3d RotationFromRodrigues(const Vec3d& rvec) {
  const double angle = rvec.norm();
  if (angle == 0) return Mat3d::Identity();
  return Eigen::AngleAxisd(angle, rvec / angle).toRotationMatrix();
}

Vec3d RodriguesFromRotation(const Mat3d& rotation) {
  const Eigen::AngleAxisd angle_axis(rotation);
  return angle_axis.angle() * angle_axis.axis();
}

// An optional integer scalar; returns false when absent.
bool ReadOptionalInt(const YamlValue* value, const std::string& source, const std::string& camera,
                     const std::string& key, int* result) {
  if (value == nullptr) return false;
  const std::string where = ValuePlace(camera, *value);
  if (value->kind != YamlValue::Kind::kScalar || !value->scalar.IsNumber())
    throw InputError(source, where, "'" + key + "' must be an integer");
  const double v = value->scalar.number;
  if (v != std::round(v) || !(v > 0) || v > 1e6)
    throw InputError(source, where, fmt::format("'{}' = {} is not a positive integer", key, v));
  *result = static_cast<int>(v);
  return true;
}

std::vector<std::string> ReadNames(const YamlDocument& document, bool required) {
  const std::string& source = document.source;
  const YamlValue* value = document.Find("names");
  if (value == nullptr) {
    if (required) throw InputError(source, "", "missing 'names' (the list of camera names)");
    return {};
  }
  const std::string where = ValuePlace("'names'", *value);
  if (value->kind != YamlValue::Kind::kList)
    throw InputError(source, where, "must be a sequence of camera names");
  std::vector<std::string> names;
  for (const YamlScalar& item : value->list) {
    const std::string item_place =
        fmt::format("'names' item {} (line {})", names.size(), item.line);
    if (item.kind == YamlScalar::Kind::kString) {
      names.push_back(item.text);
    } else if (item.kind == YamlScalar::Kind::kInteger) {
      names.push_back(std::to_string(item.integer));
    } else {
      throw InputError(source, item_place, "camera names must be strings");
    }
    if (names.back().empty()) throw InputError(source, item_place, "camera name is empty");
  }
  if (required && names.empty()) throw InputError(source, where, "the list is empty");
  return names;
}

// Camera names become parts of YAML keys (K_<name>), which OpenCV restricts.
void CheckYamlKeyName(const Camera& camera, const std::string& source) {
  for (char c : camera.name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok)
      throw InputError(source, CameraPlace(camera.name),
                       fmt::format("character '{}' cannot appear in an OpenCV YAML key; use "
                                   "letters, digits, '_' and '-'",
                                   c));
  }
}

void WriteNames(cv::FileStorage& storage, const std::vector<Camera>& cameras) {
  storage << "names"
          << "[";
  for (const Camera& camera : cameras) storage << camera.name;
  storage << "]";
}

}  // namespace

void CalibrationReadOptions::Check() const {
  if (default_width < 0)
    throw InputError("CalibrationReadOptions", "default_width",
                     fmt::format("{} must be >= 0", default_width));
  if (default_height < 0)
    throw InputError("CalibrationReadOptions", "default_height",
                     fmt::format("{} must be >= 0", default_height));
  if (!(rotation_agreement_tol > 0))
    throw InputError("CalibrationReadOptions", "rotation_agreement_tol",
                     fmt::format("{} must be > 0", rotation_agreement_tol));
}

// ---- vbc JSON ----------------------------------------------------------------------------------

Json CameraToJson(const Camera& camera) {
  const Mat3d r = camera.cam_from_world.linear();
  const Vec3d t = camera.cam_from_world.translation();
  Json j;
  j["name"] = camera.name;
  j["width"] = camera.width;
  j["height"] = camera.height;
  j["fx"] = camera.fx;
  j["fy"] = camera.fy;
  j["cx"] = camera.cx;
  j["cy"] = camera.cy;
  j["dist"] = std::vector<double>(camera.dist.begin(), camera.dist.end());
  j["R"] = {r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)};
  j["t"] = {t.x(), t.y(), t.z()};
  return j;
}

Camera CameraFromJson(const Json& object, const std::string& source, int index) {
  std::string where = fmt::format("cameras[{}]", index);
  if (!object.is_object()) throw InputError(source, where, "expected a camera object");
  Camera camera;
  if (!object.contains("name") || !object.at("name").is_string())
    throw InputError(source, where, "missing string field 'name'");
  camera.name = object.at("name").get<std::string>();
  where += " (" + CameraPlace(camera.name) + ")";
  camera.width = GetInt(object, "width", source, where);
  camera.height = GetInt(object, "height", source, where);
  camera.fx = GetNumber(object, "fx", source, where);
  camera.fy = GetNumber(object, "fy", source, where);
  camera.cx = GetNumber(object, "cx", source, where);
  camera.cy = GetNumber(object, "cy", source, where);
  if (object.contains("dist")) {
    const std::vector<double> d = GetNumbers(object, "dist", 5, source, where);
    std::copy(d.begin(), d.end(), camera.dist.begin());
  }
  const std::vector<double> r = GetNumbers(object, "R", 9, source, where);
  const std::vector<double> t = GetNumbers(object, "t", 3, source, where);
  Mat3d rot;
  for (int i = 0; i < 9; ++i) rot(i / 3, i % 3) = r[i];
  camera.cam_from_world.linear() = rot;
  camera.cam_from_world.translation() = Vec3d(t[0], t[1], t[2]);
  camera.Check(source);
  return camera;
}

std::vector<Camera> ReadCamerasJson(const fs::path& path) {
  const std::string source = path.string();
  const Json root = ReadJsonFile(path);
  if (!root.is_object() || !root.contains("cameras") || !root.at("cameras").is_array())
    throw InputError(source, "", "expected an object with a \"cameras\" array");
  const Json& list = root.at("cameras");
  if (list.empty()) throw InputError(source, "\"cameras\"", "the list is empty");
  std::vector<Camera> cameras;
  for (size_t i = 0; i < list.size(); ++i)
    cameras.push_back(CameraFromJson(list[i], source, static_cast<int>(i)));
  CheckNames(cameras, source);
  return cameras;
}

void WriteCamerasJson(const fs::path& path, const std::vector<Camera>& cameras) {
  CheckNames(cameras, path.string());
  Json list = Json::array();
  for (const Camera& camera : cameras) {
    camera.Check(path.string());
    list.push_back(CameraToJson(camera));
  }
  WriteJsonFile(path, Json{{"cameras", list}});
}

// ---- EasyMocap ---------------------------------------------------------------------------------

std::vector<Camera> ReadCamerasEasyMocap(const CalibrationReadOptions& options,
                                         const fs::path& intri_path, const fs::path& extri_path) {
  options.Check();
  const std::string intri_source = intri_path.string();
  const std::string extri_source = extri_path.string();
  const YamlDocument intri = ReadOpenCvYaml(intri_path);
  const YamlDocument extri = ReadOpenCvYaml(extri_path);
  const std::vector<std::string> names = ReadNames(intri, /*required=*/true);
  const std::vector<std::string> extri_names = ReadNames(extri, /*required=*/false);
  if (!extri_names.empty()) {
    // The same cameras in another order is fine (the intrinsics' order is used); different
    // cameras mean the two files do not belong together.
    std::vector<std::string> a = names, b = extri_names;
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    if (a != b) {
      throw InputError(extri_source, "'names'",
                       fmt::format("lists cameras ({}) that differ from {} ({})", JoinNames(extri_names),
                                   intri_source, JoinNames(names)));
    }
  }

  std::vector<Camera> cameras;
  for (const std::string& name : names) {
    const std::string where = CameraPlace(name);
    Camera camera;
    camera.name = name;

    // Intrinsics.
    const std::string k_key = "K_" + name;
    const cv::Mat k = ReadMatrix(intri.Find(k_key), intri_source, where, k_key);
    if (k.empty()) throw InputError(intri_source, where, "missing '" + k_key + "'");
    if (k.rows != 3 || k.cols != 3)
      throw InputError(intri_source, where,
                       fmt::format("'{}' has shape {}, expected 3x3", k_key, Shape(k)));
    if (k.at<double>(1, 0) != 0 || k.at<double>(2, 0) != 0 || k.at<double>(2, 1) != 0 ||
        k.at<double>(2, 2) != 1)
      throw InputError(intri_source, where,
                       "'" + k_key + "' must have the form [fx 0 cx; 0 fy cy; 0 0 1]");
    if (k.at<double>(0, 1) != 0)
      throw InputError(
          intri_source, where,
          fmt::format("'{}' has skew {}; only zero skew is supported", k_key, k.at<double>(0, 1)));
    camera.fx = k.at<double>(0, 0);
    camera.fy = k.at<double>(1, 1);
    camera.cx = k.at<double>(0, 2);
    camera.cy = k.at<double>(1, 2);

    std::string dist_key = "dist_" + name;
    if (!intri.Find(dist_key) && intri.Find("D_" + name)) dist_key = "D_" + name;
    const std::vector<double> dist =
        ReadVector(intri.Find(dist_key), {4, 5, 8}, intri_source, where, dist_key);
    for (size_t i = 0; i < dist.size(); ++i) {
      if (i < 5) {
        camera.dist[i] = dist[i];
      } else if (dist[i] != 0) {
        throw InputError(intri_source, where,
                         fmt::format("'{}' coefficient k{} = {} is not zero; only k1 k2 p1 p2 k3 "
                                     "are supported",
                                     dist_key, i - 1, dist[i]));
      }
    }

    int width = 0, height = 0;
    const bool has_w =
        ReadOptionalInt(intri.Find("W_" + name), intri_source, where, "W_" + name, &width);
    const bool has_h =
        ReadOptionalInt(intri.Find("H_" + name), intri_source, where, "H_" + name, &height);
    if (has_w != has_h)
      throw InputError(intri_source, where,
                       fmt::format("has '{}' but no '{}'", has_w ? "W_" + name : "H_" + name,
                                   has_w ? "H_" + name : "W_" + name));
    if (!has_w) {
      width = options.default_width > 0 ? options.default_width
                                        : static_cast<int>(std::lround(2 * camera.cx + 1));
      height = options.default_height > 0 ? options.default_height
                                          : static_cast<int>(std::lround(2 * camera.cy + 1));
    }
    camera.width = width;
    camera.height = height;

    // Extrinsics.
    const std::string rot_key = "Rot_" + name, r_key = "R_" + name, t_key = "T_" + name;
    const cv::Mat rot = ReadMatrix(extri.Find(rot_key), extri_source, where, rot_key);
    const cv::Mat r = ReadMatrix(extri.Find(r_key), extri_source, where, r_key);
    if (rot.empty() && r.empty())
      throw InputError(extri_source, where,
                       "missing rotation: neither '" + rot_key + "' nor '" + r_key + "'");
    if (!rot.empty() && (rot.rows != 3 || rot.cols != 3))
      throw InputError(extri_source, where,
                       fmt::format("'{}' has shape {}, expected 3x3", rot_key, Shape(rot)));
    Mat3d r_from_r_key = Mat3d::Identity();
    if (!r.empty()) {
      if (r.rows == 3 && r.cols == 3) {
        r_from_r_key = ToMat3d(r);
      } else if ((r.rows == 3 && r.cols == 1) || (r.rows == 1 && r.cols == 3)) {
        r_from_r_key =
            RotationFromRodrigues(Vec3d(r.at<double>(0), r.at<double>(1), r.at<double>(2)));
      } else {
        throw InputError(
            extri_source, where,
            fmt::format("'{}' has shape {}, expected 3x1 (Rodrigues) or 3x3", r_key, Shape(r)));
      }
    }
    const Mat3d rotation = rot.empty() ? r_from_r_key : ToMat3d(rot);
    if (!rot.empty() && !r.empty()) {
      const double diff = (rotation - r_from_r_key).norm();
      if (diff > options.rotation_agreement_tol)
        throw InputError(extri_source, where,
                         fmt::format("'{}' and '{}' disagree (|difference| = {:.3g} > {:.3g})",
                                     rot_key, r_key, diff, options.rotation_agreement_tol));
    }
    const std::vector<double> t = ReadVector(extri.Find(t_key), {3}, extri_source, where, t_key);
    if (t.empty()) throw InputError(extri_source, where, "missing '" + t_key + "'");
    camera.cam_from_world.linear() = rotation;
    camera.cam_from_world.translation() = Vec3d(t[0], t[1], t[2]);

    camera.Check(intri_source + " + " + extri_source);
    cameras.push_back(camera);
  }
  CheckNames(cameras, intri_source);
  return cameras;
}

void WriteCamerasEasyMocap(const std::vector<Camera>& cameras, const fs::path& intri_path,
                           const fs::path& extri_path) {
  const std::string source = intri_path.string();
  if (cameras.empty()) throw InputError(source, "", "no cameras to write");
  CheckNames(cameras, source);
  for (const Camera& camera : cameras) {
    camera.Check(source);
    CheckYamlKeyName(camera, source);
  }

  // Opens `tmp` for writing (the extension .yml selects YAML) and throws if OpenCV cannot.
  const auto open = [](const fs::path& tmp, const fs::path& target) {
    cv::FileStorage storage;
    try {
      storage.open(tmp.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    } catch (const cv::Exception& e) {
      throw InputError(target.string(), "", "cannot write: " + e.msg);
    }
    if (!storage.isOpened()) throw InputError(target.string(), "", "cannot open for writing");
    return storage;
  };

  WriteFileAtomically(intri_path, [&](const fs::path& tmp) {
    cv::FileStorage storage = open(tmp, intri_path);
    WriteNames(storage, cameras);
    for (const Camera& camera : cameras) {
      storage << "K_" + camera.name << ToCvMat(camera.K());
      cv::Mat dist(1, 5, CV_64F);
      for (int i = 0; i < 5; ++i) dist.at<double>(i) = camera.dist[i];
      storage << "dist_" + camera.name << dist;
      storage << "H_" + camera.name << camera.height;
      storage << "W_" + camera.name << camera.width;
    }
    storage.release();
  });

  WriteFileAtomically(extri_path, [&](const fs::path& tmp) {
    cv::FileStorage storage = open(tmp, extri_path);
    WriteNames(storage, cameras);
    for (const Camera& camera : cameras) {
      const Mat3d rot = camera.cam_from_world.linear();
      const Vec3d r = RodriguesFromRotation(rot);
      const Vec3d t = camera.cam_from_world.translation();
      storage << "R_" + camera.name << (cv::Mat_<double>(3, 1) << r.x(), r.y(), r.z());
      storage << "Rot_" + camera.name << ToCvMat(rot);
      storage << "T_" + camera.name << (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
    }
    storage.release();
  });
}

// ---- Either form -------------------------------------------------------------------------------

std::vector<Camera> ReadCameras(const CalibrationReadOptions& options, const fs::path& path) {
  const std::string accepted =
      "expected a .json calibration, a folder with intri.yml and extri.yml, or an intri*.yml file";
  if (!fs::exists(path)) throw InputError(path.string(), "", "no such file or folder; " + accepted);
  if (fs::is_directory(path)) {
    const fs::path intri = path / "intri.yml", extri = path / "extri.yml";
    if (!fs::exists(intri) || !fs::exists(extri))
      throw InputError(path.string(), "",
                       fmt::format("folder lacks {}; {}",
                                   !fs::exists(intri) ? "intri.yml" : "extri.yml", accepted));
    return ReadCamerasEasyMocap(options, intri, extri);
  }
  const std::string ext = ToLower(path.extension().string());
  if (ext == ".json") return ReadCamerasJson(path);
  const std::string filename = path.filename().string();
  const size_t at = filename.find("intri");
  if ((ext == ".yml" || ext == ".yaml") && at != std::string::npos) {
    std::string extri_name = filename;
    extri_name.replace(at, 5, "extri");
    return ReadCamerasEasyMocap(options, path, path.parent_path() / extri_name);
  }
  throw InputError(path.string(), "", accepted);
}

}  // namespace vbc
