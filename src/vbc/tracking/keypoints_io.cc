#include "vbc/tracking/keypoints_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/strings.h"

namespace vbc {

namespace fs = std::filesystem;

const char* KeypointModelToString(KeypointModel model) {
  switch (model) {
    case KeypointModel::kAuto: return "auto";
    case KeypointModel::kBody25: return "body_25";
    case KeypointModel::kBody25B: return "body_25b";
    case KeypointModel::kCoco18: return "coco";
  }
  return "?";
}

KeypointModel KeypointModelFromString(const std::string& name) {
  for (KeypointModel m : {KeypointModel::kAuto, KeypointModel::kBody25, KeypointModel::kBody25B,
                          KeypointModel::kCoco18}) {
    if (ToLower(name) == KeypointModelToString(m)) return m;
  }
  throw InputError("keypoint model '" + name + "': expected one of auto, body_25, body_25b, coco");
}

int KeypointModelNumPoints(KeypointModel model) {
  switch (model) {
    case KeypointModel::kAuto: return 0;
    case KeypointModel::kBody25:
    case KeypointModel::kBody25B: return 25;
    case KeypointModel::kCoco18: return 18;
  }
  return 0;
}

std::vector<PersonKeypoints> ParseKeypointJson(const Json& json, const std::string& source) {
  if (!json.is_object() || !json.contains("people")) {
    throw InputError(source, "", "expected an object with a \"people\" array (OpenPose keypoints)");
  }
  const Json& people = json.at("people");
  if (!people.is_array()) throw InputError(source, "\"people\"", "expected an array");
  std::vector<PersonKeypoints> result;
  for (size_t i = 0; i < people.size(); ++i) {
    const std::string where = "person " + std::to_string(i);
    const Json& person = people[i];
    if (!person.is_object() || !person.contains("pose_keypoints_2d")) {
      throw InputError(source, where, "missing \"pose_keypoints_2d\"");
    }
    const Json& values = person.at("pose_keypoints_2d");
    if (!values.is_array() || values.empty() || values.size() % 3 != 0) {
      throw InputError(source, where,
                       fmt::format("\"pose_keypoints_2d\" has {} values, expected 3 per keypoint (x, y, confidence)",
                                   values.is_array() ? values.size() : 0));
    }
    PersonKeypoints p;
    p.points.resize(values.size() / 3);
    for (size_t k = 0; k < values.size(); ++k) {
      if (!values[k].is_number()) {
        throw InputError(source, fmt::format("{}, keypoint {}", where, k / 3),
                         "expected a number, got " + values[k].dump());
      }
      const double v = values[k].get<double>();
      if (!std::isfinite(v)) {
        throw InputError(source, fmt::format("{}, keypoint {}", where, k / 3), "value is not finite");
      }
      p.points[k / 3][k % 3] = v;
    }
    for (size_t k = 0; k < p.points.size(); ++k) {
      double& c = p.points[k].z();
      if (c < 0) {
        throw InputError(source, fmt::format("{}, keypoint {}", where, k),
                         fmt::format("negative confidence {}", c));
      }
      c = std::min(c, 1.0);
    }
    result.push_back(std::move(p));
  }
  return result;
}

std::vector<PersonKeypoints> ReadKeypointFile(const fs::path& path) {
  Json json;
  try {
    json = ReadJsonFile(path);
  } catch (const nlohmann::json::exception& e) {  // e.g. a number out of range
    throw InputError(path.string(), "", std::string("malformed JSON: ") + e.what());
  }
  return ParseKeypointJson(json, path.string());
}

int KeypointFrameIndex(const fs::path& file) {
  std::string stem = file.filename().string();
  for (const std::string suffix : {"_keypoints.json", ".json"}) {
    if (stem.size() > suffix.size() && stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0) {
      stem.resize(stem.size() - suffix.size());
      break;
    }
  }
  size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  if (begin == end) throw InputError(file.string(), "", "no frame number in the file name");
  while (end - begin > 1 && stem[begin] == '0') ++begin;  // OpenPose pads to 12 digits
  if (end - begin > 9) throw InputError(file.string(), "", "frame number too large");
  return std::stoi(stem.substr(begin, end - begin));
}

int MatchKeypointFolder(const std::string& folder_name, const std::vector<std::string>& camera_names) {
  int best = -1;
  for (size_t c = 0; c < camera_names.size(); ++c) {
    const std::string& name = camera_names[c];
    const bool match = folder_name == name ||
                       (folder_name.size() > name.size() && folder_name.compare(0, name.size(), name) == 0 &&
                        !std::isalnum(static_cast<unsigned char>(folder_name[name.size()])));
    if (match && (best < 0 || name.size() > camera_names[best].size())) best = static_cast<int>(c);
  }
  return best;
}

namespace {

bool Has(const PersonKeypoints& p, std::initializer_list<int> indices) {
  for (int i : indices) {
    if (p.points[i].z() <= 0) return false;
  }
  return true;
}

}  // namespace

KeypointModel DetectBody25Model(const std::vector<PersonKeypoints>& people, const std::string& source) {
  int votes_25 = 0, votes_25b = 0;
  for (const PersonKeypoints& p : people) {
    if (p.points.size() != 25 || !Has(p, {0, 1, 2, 5, 6})) continue;
    const Vec2d k0 = p.points[0].head<2>(), k1 = p.points[1].head<2>(), k2 = p.points[2].head<2>(),
                k5 = p.points[5].head<2>(), k6 = p.points[6].head<2>();
    // BODY_25 reading: neck 1 midway between shoulders 2 and 5.
    const double width_25 = (k2 - k5).norm();
    // BODY_25B reading: left eye 1 next to the nose 0, shoulders 5 and 6.
    const double width_25b = (k5 - k6).norm();
    if (width_25 <= 1e-6 || width_25b <= 1e-6) continue;
    const double misfit_25 = (k1 - 0.5 * (k2 + k5)).norm() / width_25;
    const double misfit_25b = (k1 - k0).norm() / width_25b;
    if (misfit_25 < misfit_25b) ++votes_25;
    if (misfit_25b < misfit_25) ++votes_25b;
  }
  if (votes_25 == votes_25b) {
    throw InputError(source, "",
                     fmt::format("cannot tell BODY_25 from BODY_25B keypoints ({} votes each); give the model "
                                 "explicitly (body_25 or body_25b)",
                                 votes_25));
  }
  VBC_LOG_DEBUG("{}: keypoint model votes body_25 {}, body_25b {}", source, votes_25, votes_25b);
  return votes_25 > votes_25b ? KeypointModel::kBody25 : KeypointModel::kBody25B;
}

int MostConfidentPerson(const std::vector<PersonKeypoints>& people) {
  int best = -1;
  double best_mean = -1;
  for (size_t i = 0; i < people.size(); ++i) {
    double sum = 0;
    for (const Vec3d& k : people[i].points) sum += k.z();
    const double mean = people[i].points.empty() ? 0 : sum / people[i].points.size();
    if (mean > best_mean) {
      best_mean = mean;
      best = static_cast<int>(i);
    }
  }
  return best;
}

KeypointFrames ReadKeypointFolder(const fs::path& dir, const std::vector<std::string>& camera_names,
                                  KeypointModel model) {
  if (!fs::is_directory(dir)) throw InputError(dir.string(), "", "not a folder (expected one keypoint folder per camera)");
  KeypointFrames result;
  result.cameras = camera_names;
  result.folders.resize(camera_names.size());
  result.frames.resize(camera_names.size());

  // Subfolders -> cameras.
  std::vector<fs::path> subfolders;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.is_directory() && e.path().filename().string().rfind('.', 0) != 0) subfolders.push_back(e.path());
  }
  std::sort(subfolders.begin(), subfolders.end());
  for (const fs::path& sub : subfolders) {
    const int c = MatchKeypointFolder(sub.filename().string(), camera_names);
    if (c < 0) {
      throw InputError(sub.string(), "",
                       "keypoint folder of no calibration camera (expected a folder named after a camera, "
                       "optionally followed by e.g. _json; cameras: " + JoinNames(camera_names) + ")");
    }
    if (!result.folders[c].empty()) {
      throw InputError(sub.string(), "",
                       fmt::format("second keypoint folder of camera '{}' (the first is {})", camera_names[c],
                                   result.folders[c].string()));
    }
    result.folders[c] = sub;
  }

  // Files.
  int num_points = 0;
  std::string num_points_file;
  std::vector<PersonKeypoints> best_people;  // each file's most confident person, for detection
  for (size_t c = 0; c < camera_names.size(); ++c) {
    if (result.folders[c].empty()) {
      VBC_LOG_INFO("{}: no keypoint folder for camera '{}'", dir.string(), camera_names[c]);
      continue;
    }
    std::vector<fs::path> files;
    for (const fs::directory_entry& e : fs::directory_iterator(result.folders[c])) {
      if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    std::map<int, fs::path> file_of_frame;
    for (const fs::path& file : files) {
      const int frame = KeypointFrameIndex(file);
      if (auto [it, inserted] = file_of_frame.emplace(frame, file); !inserted) {
        throw InputError(file.string(), "", fmt::format("second file of frame {} (the first is {})", frame, it->second.string()));
      }
      std::vector<PersonKeypoints> people = ReadKeypointFile(file);
      for (size_t i = 0; i < people.size(); ++i) {
        const int n = static_cast<int>(people[i].points.size());
        if (n != 25 && n != 18) {
          throw InputError(file.string(), "person " + std::to_string(i),
                           fmt::format("{} keypoints: expected 25 (body_25, body_25b) or 18 (coco)", n));
        }
        if (model != KeypointModel::kAuto && n != KeypointModelNumPoints(model)) {
          throw InputError(file.string(), "person " + std::to_string(i),
                           fmt::format("{} keypoints, but model {} has {}", n, KeypointModelToString(model),
                                       KeypointModelNumPoints(model)));
        }
        if (num_points == 0) {
          num_points = n;
          num_points_file = file.string();
        } else if (n != num_points) {
          throw InputError(file.string(), "person " + std::to_string(i),
                           fmt::format("{} keypoints, but {} has {}", n, num_points_file, num_points));
        }
      }
      if (const int best = MostConfidentPerson(people); best >= 0) best_people.push_back(people[best]);
      result.frames[c][frame] = std::move(people);
    }
  }

  // Model.
  if (model != KeypointModel::kAuto) {
    result.model = model;
  } else if (num_points == 18) {
    result.model = KeypointModel::kCoco18;
  } else if (num_points == 25) {
    result.model = DetectBody25Model(best_people, dir.string());
  } else {
    throw InputError(dir.string(), "", "no person in any keypoint file: cannot detect the keypoint model");
  }
  return result;
}

std::vector<KeypointJoint> CanonicalKeypointMap(KeypointModel model) {
  using J = CanonicalJoint;
  auto joint = [](J j, std::vector<int> k) { return KeypointJoint{static_cast<int>(j), std::move(k)}; };
  switch (model) {
    case KeypointModel::kBody25:
      return {joint(J::kPelvis, {9, 12}), joint(J::kNeck, {1}),
              joint(J::kLeftShoulder, {5}), joint(J::kLeftElbow, {6}), joint(J::kLeftWrist, {7}),
              joint(J::kRightShoulder, {2}), joint(J::kRightElbow, {3}), joint(J::kRightWrist, {4}),
              joint(J::kLeftHip, {12}), joint(J::kLeftKnee, {13}), joint(J::kLeftAnkle, {14}),
              joint(J::kRightHip, {9}), joint(J::kRightKnee, {10}), joint(J::kRightAnkle, {11})};
    case KeypointModel::kBody25B:
      return {joint(J::kPelvis, {11, 12}), joint(J::kNeck, {17}),
              joint(J::kLeftShoulder, {5}), joint(J::kLeftElbow, {7}), joint(J::kLeftWrist, {9}),
              joint(J::kRightShoulder, {6}), joint(J::kRightElbow, {8}), joint(J::kRightWrist, {10}),
              joint(J::kLeftHip, {11}), joint(J::kLeftKnee, {13}), joint(J::kLeftAnkle, {15}),
              joint(J::kRightHip, {12}), joint(J::kRightKnee, {14}), joint(J::kRightAnkle, {16})};
    case KeypointModel::kCoco18:
      return {joint(J::kPelvis, {8, 11}), joint(J::kNeck, {1}),
              joint(J::kLeftShoulder, {5}), joint(J::kLeftElbow, {6}), joint(J::kLeftWrist, {7}),
              joint(J::kRightShoulder, {2}), joint(J::kRightElbow, {3}), joint(J::kRightWrist, {4}),
              joint(J::kLeftHip, {11}), joint(J::kLeftKnee, {12}), joint(J::kLeftAnkle, {13}),
              joint(J::kRightHip, {8}), joint(J::kRightKnee, {9}), joint(J::kRightAnkle, {10})};
    case KeypointModel::kAuto: break;
  }
  throw InputError("keypoint model 'auto': the joint map needs a detected model (body_25, body_25b or coco)");
}

CanonicalJointPixels CanonicalJointsOfPerson(const PersonKeypoints& person,
                                             const std::vector<KeypointJoint>& map) {
  CanonicalJointPixels result;
  result.pixel.fill(Vec2d::Zero());
  result.confidence.fill(0.0);
  for (const KeypointJoint& j : map) {
    VBC_CHECK(j.canonical >= 0 && j.canonical < kNumCanonicalJoints && !j.keypoints.empty());
    Vec2d sum = Vec2d::Zero();
    double confidence = 1;
    for (int k : j.keypoints) {
      VBC_CHECK_LT(k, static_cast<int>(person.points.size()));
      sum += person.points[k].head<2>();
      confidence = std::min(confidence, person.points[k].z());
    }
    if (confidence <= 0) continue;
    result.pixel[j.canonical] = sum / static_cast<double>(j.keypoints.size());
    result.confidence[j.canonical] = confidence;
  }
  return result;
}

}  // namespace vbc
