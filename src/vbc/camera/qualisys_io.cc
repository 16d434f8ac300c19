#include "vbc/camera/qualisys_io.h"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <cmath>
#include <cstdlib>
#include <map>

#include "vbc/util/exception.h"
#include "vbc/util/file_read.h"

namespace vbc {
namespace {

// The attributes of the first element <tag ...> inside [begin, end) of `xml`, or nullopt-like
// empty map with found=false.
bool FindElement(const std::string& xml, const std::string& tag, size_t begin, size_t end,
                 std::map<std::string, std::string>* attributes, size_t* element_end) {
  const std::string open = "<" + tag;
  size_t at = begin;
  while (true) {
    at = xml.find(open, at);
    if (at == std::string::npos || at >= end) return false;
    const char next = at + open.size() < xml.size() ? xml[at + open.size()] : '\0';
    if (next == ' ' || next == '>' || next == '/' || next == '\t' || next == '\n' || next == '\r')
      break;
    at += open.size();
  }
  const size_t close = xml.find('>', at);
  if (close == std::string::npos) return false;
  attributes->clear();
  size_t i = at + open.size();
  while (i < close) {
    while (i < close && std::isspace(static_cast<unsigned char>(xml[i]))) ++i;
    const size_t eq = xml.find('=', i);
    if (eq == std::string::npos || eq >= close) break;
    std::string key = xml.substr(i, eq - i);
    while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
    size_t q = eq + 1;
    while (q < close && std::isspace(static_cast<unsigned char>(xml[q]))) ++q;
    if (q >= close || (xml[q] != '"' && xml[q] != '\'')) break;
    const char quote = xml[q];
    const size_t q2 = xml.find(quote, q + 1);
    if (q2 == std::string::npos) break;
    (*attributes)[key] = xml.substr(q + 1, q2 - q - 1);
    i = q2 + 1;
  }
  *element_end = close + 1;
  return true;
}

double Number(const std::map<std::string, std::string>& attributes, const std::string& tag,
              const std::string& key, const std::string& source, const std::string& where) {
  const auto it = attributes.find(key);
  if (it == attributes.end())
    throw InputError(source, where, fmt::format("<{}> lacks attribute '{}'", tag, key));
  const char* text = it->second.c_str();
  char* end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value))
    throw InputError(source, where,
                     fmt::format("<{}> attribute '{}' is not a finite number: '{}'", tag, key,
                                 it->second));
  return value;
}

}  // namespace

std::vector<Camera> ParseQualisysCalibration(const std::string& xml, const std::string& source) {
  if (xml.find("<calibration") == std::string::npos)
    throw InputError(source, "", "not a Qualisys calibration (no <calibration> element)");
  std::vector<Camera> cameras;
  size_t at = 0;
  int index = 0;
  std::map<std::string, std::string> cam_attr, attr;
  size_t element_end = 0;
  while (FindElement(xml, "camera", at, xml.size(), &cam_attr, &element_end)) {
    const size_t block_end_tag = xml.find("</camera>", element_end);
    if (block_end_tag == std::string::npos)
      throw InputError(source, fmt::format("camera {}", index), "unterminated <camera> element");
    const std::string name =
        cam_attr.count("serial") ? cam_attr["serial"] : fmt::format("cam{:02d}", index + 1);
    const std::string where = fmt::format("camera '{}'", name);
    at = block_end_tag + 9;
    ++index;
    if (cam_attr.count("active") && cam_attr["active"] == "0") continue;
    if (cam_attr.count("viewrotation") && cam_attr["viewrotation"] != "0")
      throw InputError(source, where,
                       fmt::format("viewrotation={} is not supported (only 0)",
                                   cam_attr["viewrotation"]));
    size_t unused = 0;
    Camera camera;
    camera.name = name;
    if (!FindElement(xml, "fov_video", element_end, block_end_tag, &attr, &unused))
      throw InputError(source, where, "lacks <fov_video>");
    const double left = Number(attr, "fov_video", "left", source, where);
    const double right = Number(attr, "fov_video", "right", source, where);
    const double top = Number(attr, "fov_video", "top", source, where);
    const double bottom = Number(attr, "fov_video", "bottom", source, where);
    camera.width = static_cast<int>(std::lround(right - left + 1));
    camera.height = static_cast<int>(std::lround(bottom - top + 1));

    if (!FindElement(xml, "intrinsic", element_end, block_end_tag, &attr, &unused))
      throw InputError(source, where, "lacks <intrinsic>");
    camera.fx = Number(attr, "intrinsic", "focalLengthU", source, where) / 64.0;
    camera.fy = Number(attr, "intrinsic", "focalLengthV", source, where) / 64.0;
    camera.cx = Number(attr, "intrinsic", "centerPointU", source, where) / 64.0 - left;
    camera.cy = Number(attr, "intrinsic", "centerPointV", source, where) / 64.0 - top;
    camera.dist = {Number(attr, "intrinsic", "radialDistortion1", source, where),
                   Number(attr, "intrinsic", "radialDistortion2", source, where),
                   Number(attr, "intrinsic", "tangentalDistortion1", source, where),
                   Number(attr, "intrinsic", "tangentalDistortion2", source, where),
                   Number(attr, "intrinsic", "radialDistortion3", source, where)};

    if (!FindElement(xml, "transform", element_end, block_end_tag, &attr, &unused))
      throw InputError(source, where, "lacks <transform>");
    Mat3d qtm_cam_from_world;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        qtm_cam_from_world(r, c) =
            Number(attr, "transform", fmt::format("r{}{}", r + 1, c + 1), source, where);
    const Vec3d position(Number(attr, "transform", "x", source, where) / 1000.0,
                         Number(attr, "transform", "y", source, where) / 1000.0,
                         Number(attr, "transform", "z", source, where) / 1000.0);
    // Re-orthonormalize (the file has ~16 digits; SVD keeps it a proper rotation).
    Eigen::JacobiSVD<Mat3d> svd(qtm_cam_from_world, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Mat3d rotation = svd.matrixU() * svd.matrixV().transpose();
    if (rotation.determinant() < 0 || (rotation - qtm_cam_from_world).norm() > 1e-3)
      throw InputError(source, where, "<transform> r11..r33 is not a rotation matrix");
    camera.cam_from_world = Rigid3d::Identity();
    // QTM's camera frame looks along -z with y up: OpenCV cam = diag(1, -1, -1) * QTM cam
    // (see the header for how this was established).
    const Mat3d cam_from_world = Eigen::Vector3d(1, -1, -1).asDiagonal() * rotation;
    camera.cam_from_world.linear() = cam_from_world;
    camera.cam_from_world.translation() = -cam_from_world * position;
    camera.Check(source);
    cameras.push_back(camera);
  }
  if (cameras.empty()) throw InputError(source, "", "no active <camera> elements");
  return cameras;
}

std::vector<Camera> ReadQualisysCalibration(const std::filesystem::path& qca_file) {
  return ParseQualisysCalibration(ReadFileToString(qca_file), qca_file.string());
}

}  // namespace vbc
