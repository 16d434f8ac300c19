#include "vbc/tracking/markers_io.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <map>

#include "vbc/util/exception.h"
#include "vbc/util/file_read.h"
#include "vbc/util/strings.h"

namespace vbc {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Lines without their line ending ("\n" or "\r\n").
std::vector<std::string> SplitLines(const std::string& text) {
  std::vector<std::string> lines = SplitString(text, '\n');
  for (std::string& line : lines) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
  }
  if (!lines.empty() && lines.back().empty()) lines.pop_back();
  return lines;
}

bool ParseDouble(const std::string& field, double* value) {
  const std::string s = Trim(field);
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, *value);
  return ec == std::errc() && ptr == end && std::isfinite(*value);
}

std::string Line(size_t index) { return "line " + std::to_string(index + 1); }

}  // namespace

MarkerTrack ParseTrc(const std::string& text, const std::string& source) {
  const std::vector<std::string> lines = SplitLines(text);
  if (lines.size() < 5) {
    throw InputError(source, "", fmt::format("{} lines: a TRC file has 5 header lines (PathFileType, header names, "
                                             "header values, marker names, X1 Y1 Z1)", lines.size()));
  }
  if (lines[0].rfind("PathFileType", 0) != 0) {
    throw InputError(source, Line(0), "expected 'PathFileType' (not a TRC file)");
  }

  // Header names and values (lines 2 and 3).
  const std::vector<std::string> header_names = SplitString(lines[1], '\t');
  const std::vector<std::string> header_values = SplitString(lines[2], '\t');
  std::map<std::string, std::string> header;
  for (size_t i = 0; i < header_names.size(); ++i) {
    const std::string name = Trim(header_names[i]);
    if (!name.empty()) header[name] = i < header_values.size() ? Trim(header_values[i]) : "";
  }
  auto header_number = [&](const std::string& name) {
    const auto it = header.find(name);
    if (it == header.end()) throw InputError(source, Line(1), "missing header field '" + name + "'");
    double v = 0;
    if (!ParseDouble(it->second, &v)) {
      throw InputError(source, Line(2), fmt::format("{} '{}': expected a number", name, it->second));
    }
    return v;
  };
  MarkerTrack track;
  track.rate = header_number("DataRate");
  if (track.rate <= 0) throw InputError(source, Line(2), fmt::format("DataRate {}: expected > 0", track.rate));
  const double num_frames = header_number("NumFrames");
  const double num_markers = header_number("NumMarkers");
  if (!header.count("Units")) throw InputError(source, Line(1), "missing header field 'Units'");
  track.units = header["Units"];
  double scale = 0;
  if (track.units == "m") {
    scale = 1;
  } else if (track.units == "cm") {
    scale = 0.01;
  } else if (track.units == "mm") {
    scale = 0.001;
  } else {
    throw InputError(source, Line(2), "Units '" + track.units + "': expected m, cm or mm");
  }

  // Marker names (line 4): Frame#, Time, then each name followed by two empty fields.
  const std::vector<std::string> name_fields = SplitString(lines[3], '\t');
  if (name_fields.size() < 2 || Trim(name_fields[0]) != "Frame#") {
    throw InputError(source, Line(3), "expected 'Frame#', 'Time' and the marker names");
  }
  for (size_t i = 2; i < name_fields.size(); ++i) {
    const std::string name = Trim(name_fields[i]);
    if (name.empty()) continue;
    if ((i - 2) % 3 != 0) {
      throw InputError(source, Line(3), fmt::format("marker name '{}' in column {}: names come every third column", name, i + 1));
    }
    track.names.push_back(name);
  }
  const int markers = static_cast<int>(track.names.size());
  if (num_markers != markers) {
    throw InputError(source, Line(2), fmt::format("NumMarkers is {} but line 4 names {} markers", num_markers, markers));
  }

  // Data rows (after line 5; blank lines skipped).
  const size_t fields_per_row = 2 + 3 * static_cast<size_t>(markers);
  for (size_t l = 5; l < lines.size(); ++l) {
    if (Trim(lines[l]).empty()) continue;
    const std::vector<std::string> fields = SplitString(lines[l], '\t');
    if (fields.size() < fields_per_row) {
      throw InputError(source, Line(l), fmt::format("truncated row: {} fields, expected {} (Frame#, Time, 3 x {} markers)",
                                                    fields.size(), fields_per_row, markers));
    }
    for (size_t i = fields_per_row; i < fields.size(); ++i) {
      if (!Trim(fields[i]).empty()) {
        throw InputError(source, Line(l), fmt::format("{} fields, expected {}", fields.size(), fields_per_row));
      }
    }
    double frame_number = 0, time = 0;
    if (!ParseDouble(fields[0], &frame_number) || frame_number != std::floor(frame_number)) {
      throw InputError(source, Line(l), "Frame# '" + fields[0] + "': expected an integer");
    }
    if (!ParseDouble(fields[1], &time)) throw InputError(source, Line(l), "Time '" + fields[1] + "': expected a number");
    std::vector<Vec3d> points(markers);
    for (int m = 0; m < markers; ++m) {
      for (int a = 0; a < 3; ++a) {
        const std::string& field = fields[2 + 3 * m + a];
        double v = kNaN;
        if (!Trim(field).empty() && !ParseDouble(field, &v)) {
          throw InputError(source, Line(l), fmt::format("marker '{}' {}: '{}' is not a number", track.names[m],
                                                        "XYZ"[a], field));
        }
        points[m][a] = std::isnan(v) ? kNaN : v * scale;
      }
    }
    track.frame_numbers.push_back(static_cast<int>(frame_number));
    track.times.push_back(time);
    track.frames.push_back(std::move(points));
  }
  if (num_frames != static_cast<double>(track.frames.size())) {
    throw InputError(source, Line(2), fmt::format("NumFrames is {} but the file has {} data rows", num_frames,
                                                  track.frames.size()));
  }
  return track;
}

MarkerTrack ReadTrc(const std::filesystem::path& path) { return ParseTrc(ReadFileToString(path), path.string()); }

std::vector<MarkerJoint> CanonicalMarkerMap(const std::vector<std::string>& names) {
  auto find = [&](const std::string& wanted) {
    for (size_t i = 0; i < names.size(); ++i) {
      if (ToLower(Trim(names[i])) == ToLower(wanted)) return static_cast<int>(i);
    }
    return -1;
  };
  using J = CanonicalJoint;
  std::vector<MarkerJoint> map;
  auto add = [&](J joint, std::vector<int> markers) {
    for (int m : markers) {
      if (m < 0) return;
    }
    map.push_back(MarkerJoint{static_cast<int>(joint), std::move(markers)});
  };
  int pelvis = -1;
  for (const char* name : {"Hip", "Pelvis", "MidHip"}) {
    if (pelvis < 0) pelvis = find(name);
  }
  if (pelvis >= 0) {
    add(J::kPelvis, {pelvis});
  } else {
    add(J::kPelvis, {find("RHip"), find("LHip")});
  }
  add(J::kNeck, {find("Neck")});
  add(J::kLeftShoulder, {find("LShoulder")});
  add(J::kLeftElbow, {find("LElbow")});
  add(J::kLeftWrist, {find("LWrist")});
  add(J::kRightShoulder, {find("RShoulder")});
  add(J::kRightElbow, {find("RElbow")});
  add(J::kRightWrist, {find("RWrist")});
  add(J::kLeftHip, {find("LHip")});
  add(J::kLeftKnee, {find("LKnee")});
  add(J::kLeftAnkle, {find("LAnkle")});
  add(J::kRightHip, {find("RHip")});
  add(J::kRightKnee, {find("RKnee")});
  add(J::kRightAnkle, {find("RAnkle")});
  return map;
}

std::array<Vec3d, kNumCanonicalJoints> CanonicalJointsOfMarkers(const std::vector<Vec3d>& markers,
                                                                const std::vector<MarkerJoint>& map) {
  std::array<Vec3d, kNumCanonicalJoints> joints;
  joints.fill(Vec3d::Constant(kNaN));
  for (const MarkerJoint& j : map) {
    VBC_CHECK(j.canonical >= 0 && j.canonical < kNumCanonicalJoints && !j.markers.empty());
    Vec3d sum = Vec3d::Zero();
    for (int m : j.markers) {
      VBC_CHECK_LT(m, static_cast<int>(markers.size()));
      sum += markers[m];  // NaN propagates
    }
    joints[j.canonical] = sum / static_cast<double>(j.markers.size());
  }
  return joints;
}

const char* UpAxisToString(UpAxis axis) { return axis == UpAxis::kY ? "y" : "z"; }

UpAxis UpAxisFromString(const std::string& name) {
  const std::string s = ToLower(name);
  if (s == "y") return UpAxis::kY;
  if (s == "z") return UpAxis::kZ;
  throw InputError("up axis '" + name + "': expected y or z");
}

Vec3d TrcToCalibrationWorld(const Vec3d& p, UpAxis calibration_up) {
  if (calibration_up == UpAxis::kY) return p;
  return Vec3d(p.z(), p.x(), p.y());
}

Vec3d CalibrationWorldToTrc(const Vec3d& p, UpAxis calibration_up) {
  if (calibration_up == UpAxis::kY) return p;
  return Vec3d(p.y(), p.z(), p.x());
}

}  // namespace vbc
