#include "vbc/tracking/keypoints3d_io.h"

#include <cctype>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "vbc/util/exception.h"
#include "vbc/util/json_io.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

// The last run of digits in the file's stem; -1 when there is none.
int FrameNumber(const fs::path& file) {
  const std::string stem = file.stem().string();
  int end = static_cast<int>(stem.size());
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  int begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  if (begin == end || end - begin > 9) return -1;
  return std::stoi(stem.substr(begin, end - begin));
}

Person3d ReadPerson(const Json& object, const std::string& file, size_t index) {
  const std::string where = fmt::format("person {}", index);
  if (!object.is_object() || !object.contains("keypoints3d") || !object["keypoints3d"].is_array())
    throw InputError(file, where, "expected an object with a \"keypoints3d\" array");
  Person3d person;
  person.id = object.contains("id") && !object["id"].is_null()
                  ? static_cast<int>(JsonToInt(object["id"], file, where + ": id", INT32_MIN, INT32_MAX))
                  : static_cast<int>(index);
  for (const Json& point : object["keypoints3d"]) {
    if (!point.is_array() || (point.size() != 3 && point.size() != 4))
      throw InputError(file, where, "a keypoint must be [x, y, z] or [x, y, z, confidence]");
    double v[4] = {0, 0, 0, 1};
    for (size_t k = 0; k < point.size(); ++k) {
      if (!point[k].is_number()) throw InputError(file, where, "a keypoint holds a non-number");
      v[k] = point[k].get<double>();
      if (!std::isfinite(v[k])) throw InputError(file, where, "a keypoint is not finite");
    }
    person.points.emplace_back(v[0], v[1], v[2]);
    person.confidence.push_back(std::clamp(v[3], 0.0, 1.0));
  }
  return person;
}

}  // namespace

Keypoints3dFrames ReadKeypoints3dFolder(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw InputError(folder.string(), "", "is not a folder of keypoints3d JSON files");
  Keypoints3dFrames out;
  int points = -1;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".json") continue;
    const std::string file = entry.path().string();
    const int frame = FrameNumber(entry.path());
    if (frame < 0) throw InputError(file, "", "the file name has no frame number");
    if (out.frames.count(frame)) throw InputError(file, "", fmt::format("a second file of frame {}", frame));
    const Json json = ReadJsonFile(entry.path());
    if (!json.is_array()) throw InputError(file, "", "expected a list of people");
    std::vector<Person3d> people;
    for (size_t i = 0; i < json.size(); ++i) {
      Person3d person = ReadPerson(json[i], file, i);
      const int n = static_cast<int>(person.points.size());
      if (n != 25 && n != 18) throw InputError(file, fmt::format("person {}", i), fmt::format("{} keypoints: expected 25 (body25) or 18 (COCO)", n));
      if (points >= 0 && n != points) throw InputError(file, fmt::format("person {}", i), fmt::format("{} keypoints, other files have {}", n, points));
      points = n;
      people.push_back(std::move(person));
    }
    out.frames[frame] = std::move(people);
  }
  if (out.frames.empty()) throw InputError(folder.string(), "", "holds no keypoints3d JSON files");
  out.model = points == 18 ? KeypointModel::kCoco18 : KeypointModel::kBody25;
  return out;
}

std::array<Vec3d, kNumCanonicalJoints> CanonicalJointsOfPerson3d(const Person3d& person,
                                                                 const std::vector<KeypointJoint>& map,
                                                                 double min_confidence) {
  std::array<Vec3d, kNumCanonicalJoints> joints;
  joints.fill(Vec3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  for (const KeypointJoint& j : map) {
    Vec3d sum = Vec3d::Zero();
    bool ok = !j.keypoints.empty();
    for (int k : j.keypoints) {
      if (k >= static_cast<int>(person.points.size()) || person.confidence[k] < min_confidence || person.confidence[k] <= 0) {
        ok = false;
        break;
      }
      sum += person.points[k];
    }
    if (ok) joints[j.canonical] = sum / static_cast<double>(j.keypoints.size());
  }
  return joints;
}

}  // namespace vbc
