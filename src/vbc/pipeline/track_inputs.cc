#include "vbc/pipeline/track_inputs.h"

#include <atomic>
#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "vbc/database/catalog.h"
#include "vbc/pipeline/track_database.h"
#include "vbc/pipeline/pose_export.h"
#include "vbc/pipeline/stored_keypoints.h"
#include "vbc/tracking/keypoints3d_io.h"
#include "vbc/tracking/keypoints_io.h"
#include "vbc/tracking/markers_io.h"
#include "vbc/tracking/surface_colours.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/parallel.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

// Share of a person's confident joints that fall on the camera's mask (within a few pixels).
double MaskSupport(const TrackInputs::Person& person, const MaskField& field, double min_confidence) {
  int confident = 0, inside = 0;
  for (const PointTarget& t : person.joints) {
    if (t.weight < min_confidence) continue;
    ++confident;
    Vec2d g;
    inside += SampleField(field.outside, t.pixel, &g) <= 8.0;
  }
  return confident > 0 ? static_cast<double>(inside) / confident : 0;
}

double TotalConfidence(const TrackInputs::Person& person) {
  double sum = 0;
  for (const PointTarget& t : person.joints) sum += t.weight;
  return sum;
}

// The rotation an import applied to the calibration's world (identity when none).
Mat3d WorldFromCalibration(const Database& db) {
  const Json& provenance = db.provenance();
  Mat3d r = Mat3d::Identity();
  if (provenance.contains("import") && provenance["import"].contains("world_from_calibration")) {
    const std::vector<double> v = provenance["import"]["world_from_calibration"].get<std::vector<double>>();
    if (v.size() == 9) r = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(v.data());
  }
  return r;
}

// Views (point x camera) of `points` that project into a camera's image, in front of it.
int ViewsInImages(const std::vector<Vec3d>& points, const std::vector<Camera>& cameras) {
  int count = 0;
  for (const Vec3d& p : points) {
    if (!p.allFinite()) continue;
    for (const Camera& camera : cameras) {
      Vec2d pixel;
      if (camera.Project(p, &pixel) && pixel.x() >= 0 && pixel.y() >= 0 && pixel.x() < camera.width &&
          pixel.y() < camera.height)
        ++count;
    }
  }
  return count;
}

// The calibration's up axis for a TRC (written Y-up by OpenSim and Pose2Sim): the one under which
// more markers of the first rows project into the cameras' images in front of them.
UpAxis DetectMarkersUp(const MarkerTrack& track, const std::vector<Camera>& cameras, const Mat3d& world_from_calibration,
                       const std::string& source) {
  int best_count = -1;
  UpAxis best = UpAxis::kY;
  for (UpAxis axis : {UpAxis::kY, UpAxis::kZ}) {
    std::vector<Vec3d> points;
    for (size_t row = 0; row < track.frames.size() && row < 10; ++row) {
      for (const Vec3d& m : track.frames[row]) {
        if (m.allFinite()) points.push_back(world_from_calibration * TrcToCalibrationWorld(m, axis));
      }
    }
    const int count = ViewsInImages(points, cameras);
    if (count > best_count) best_count = count, best = axis;
  }
  if (best_count <= 0) throw InputError(source, "", "no marker projects into any camera under either up axis (y, z): wrong calibration or units?");
  VBC_LOG_INFO("{}: markers read with the calibration's up axis {} ({} marker views in the images)", source, UpAxisToString(best), best_count);
  return best;
}

// EasyMocap's 3D keypoints are in the world of the calibration they were triangulated with:
// checked by reprojection on the first 10 frames with joints (InputError when none projects into
// any camera; a warning when under half of the views do).
void CheckKeypoints3dProject(const std::vector<CanonicalJointPositions>& rows, const std::vector<Camera>& cameras,
                             const std::string& source) {
  std::vector<Vec3d> points;
  int frames = 0;
  for (const CanonicalJointPositions& row : rows) {
    const size_t before = points.size();
    for (const Vec3d& p : row) {
      if (p.allFinite()) points.push_back(p);
    }
    if (points.size() > before && ++frames == 10) break;
  }
  if (points.empty()) throw InputError(source, "", "no frame has a 3D keypoint of a joint vbc knows");
  const int views = ViewsInImages(points, cameras);
  const int possible = static_cast<int>(points.size() * cameras.size());
  if (views == 0)
    throw InputError(source, "", fmt::format("none of the {} joints of the first {} frames projects into any of the {} cameras: "
                                             "the 3D keypoints are not in this calibration's world (another calibration, or other units?)",
                                             points.size(), frames, cameras.size()));
  if (2 * views < possible)
    VBC_LOG_WARN("{}: only {} of {} joint views of the first {} frames project into the images; is this the calibration the keypoints were triangulated with?",
                 source, views, possible, frames);
}

}  // namespace

double ResolvedImageScale(const std::vector<Camera>& cameras, double image_scale) {
  if (image_scale > 0) return image_scale;
  int side = 0;
  for (const Camera& c : cameras) side = std::max({side, c.width, c.height});
  return side > TrackerOptions::kAutoImageSide ? static_cast<double>(TrackerOptions::kAutoImageSide) / side : 1.0;
}

std::vector<Camera> TrackingCameras(const std::vector<Camera>& cameras, double image_scale) {
  image_scale = ResolvedImageScale(cameras, image_scale);
  std::vector<Camera> scaled = cameras;
  if (image_scale == 1.0) return scaled;
  for (Camera& c : scaled) {
    ScaleCameraImage(std::max(1, static_cast<int>(std::lround(c.width * image_scale))),
                     std::max(1, static_cast<int>(std::lround(c.height * image_scale))), &c);
  }
  return scaled;
}

namespace {

// A database image or mask at the tracking cameras' size (area-averaged; masks thresholded).
cv::Mat AtTrackingSize(const cv::Mat& image, const Camera& camera, bool is_mask) {
  if (image.cols == camera.width && image.rows == camera.height) return image;
  cv::Mat out;
  cv::resize(image, out, cv::Size(camera.width, camera.height), 0, 0, cv::INTER_AREA);
  if (is_mask) out = out > 127;
  return out;
}

}  // namespace

FrameObservation ReadTrackObservation(const Database& db, int sequence_id, int frame,
                                      const TrackerOptions& options, int* unsegmented) {
  const int num_cameras = db.NumCameras();
  const std::vector<Camera> cameras = TrackingCameras(db.Cameras(), options.image_scale);
  FrameObservation observation;
  observation.masks.resize(num_cameras);
  observation.gray.resize(num_cameras);
  observation.colour.resize(num_cameras);
  std::atomic<int> full{0};
  ParallelFor(num_cameras, [&](int64_t c) {
    const cv::Mat mask = AtTrackingSize(db.ReadMask(sequence_id, frame, static_cast<int>(c)), cameras[c], true);
    MaskField field = MakeMaskField(mask, options.contour_stride_px);
    // A mask covering (nearly) the whole image is no segmentation (e.g. an import without masks).
    if (field.area > 0.9 * mask.total()) {
      field = MaskField{};
      ++full;
    }
    observation.masks[c] = std::move(field);
    const bool flow = options.flow_points_per_camera > 0, colour = options.colour_weight > 0 && !observation.masks[c].empty();
    if (flow || colour) {
      const cv::Mat image = AtTrackingSize(db.ReadImage(sequence_id, frame, static_cast<int>(c)), cameras[c], false);
      if (flow) cv::cvtColor(image, observation.gray[c], cv::COLOR_BGR2GRAY);
      if (colour) observation.colour[c] = ColourImage(image, options.colour_blur_px);
    }
  });
  if (unsegmented != nullptr) *unsegmented = full.load();
  return observation;
}

void TrackInputs::AddTo(const FrameTracker& tracker, int frame, FrameObservation* observation) const {
  if (auto it = markers.find(frame); it != markers.end()) observation->markers = it->second;
  auto it = keypoints.find(frame);
  if (it == keypoints.end()) return;
  const double min_confidence = tracker.options().min_keypoint_confidence;
  for (size_t c = 0; c < it->second.size(); ++c) {
    const std::vector<Person>& people = it->second[c];
    if (people.empty()) continue;
    // The tracked person is the one the mask supports; without a mask, the most confident.
    const MaskField& field = observation->masks[c];
    int best = -1;
    double best_support = -1, best_confidence = -1;
    for (size_t p = 0; p < people.size(); ++p) {
      const double support = field.empty() ? 0 : MaskSupport(people[p], field, min_confidence);
      const double confidence = TotalConfidence(people[p]);
      if (support > best_support + 1e-9 || (std::abs(support - best_support) <= 1e-9 && confidence > best_confidence)) {
        best = static_cast<int>(p);
        best_support = support;
        best_confidence = confidence;
      }
    }
    if (!field.empty() && best_support < 0.5) continue;  // nobody on the mask: keypoints of others
    observation->keypoints.insert(observation->keypoints.end(), people[best].joints.begin(), people[best].joints.end());
  }
}

TrackInputs LoadTrackInputs(const TrackDatabaseOptions& options, const Actor& actor,
                            const Database& db) {
  TrackInputs inputs;
  const std::vector<Camera>& cameras = db.Cameras();
  const std::vector<Camera> tracking = TrackingCameras(cameras, options.tracker.image_scale);
  const std::string database = db.folder().string();
  // Keypoint and marker files number the frames of one take: the database's one sequence.
  std::vector<SequenceInfo> sequences = db.Sequences();
  if (!options.sequences.empty()) {
    std::erase_if(sequences, [&](const SequenceInfo& s) {
      return std::find(options.sequences.begin(), options.sequences.end(), s.name) == options.sequences.end();
    });
  }
  // Without --keypoints, the keypoints the database keeps for its one sequence (vbc db import
  // --keypoints).
  fs::path keypoints_dir = options.keypoints_dir;
  if (keypoints_dir.empty() && options.markers_file.empty()) {
    if (sequences.size() != 1) return inputs;
    keypoints_dir = StoredKeypoints(db.folder(), sequences.front().name);
    if (keypoints_dir.empty()) return inputs;
    VBC_LOG_INFO("{}: the keypoints it keeps for '{}'", database, sequences.front().name);
  }
  if (sequences.size() != 1)
    throw InputError(database, "", fmt::format("--keypoints/--markers number the frames of one take, but {} sequences are to be tracked: choose one with --sequences", sequences.size()));
  const SequenceInfo& sequence = sequences.front();
  const int first_frame = ImportFirstFrame(db, sequence);

  if (!keypoints_dir.empty()) {
    std::vector<std::string> names;
    for (const Camera& c : cameras) names.push_back(c.name);
    const KeypointFrames read = ReadKeypointFolder(keypoints_dir, names, KeypointModelFromString(options.keypoint_model));
    const std::vector<KeypointJoint> map = CanonicalKeypointMap(read.model);
    int files = 0;
    for (int f = 0; f < sequence.num_frames; ++f) {
      std::vector<std::vector<TrackInputs::Person>> per_camera(cameras.size());
      bool any = false;
      for (size_t c = 0; c < cameras.size(); ++c) {
        auto it = read.frames[c].find(first_frame + f);
        if (it == read.frames[c].end()) continue;
        ++files;
        for (const PersonKeypoints& person : it->second) {
          const CanonicalJointPixels joints = CanonicalJointsOfPerson(person, map);
          TrackInputs::Person p;
          for (int j = 0; j < kNumCanonicalJoints; ++j) {
            if (!(joints.confidence[j] > 0)) continue;
            // Keypoints are pixels of the full-size image: onto the tracking cameras' pixels.
            const Vec2d pixel((joints.pixel[j].x() - cameras[c].cx) / cameras[c].fx * tracking[c].fx + tracking[c].cx,
                              (joints.pixel[j].y() - cameras[c].cy) / cameras[c].fy * tracking[c].fy + tracking[c].cy);
            p.joints.push_back({static_cast<int>(c), true, actor.canonical_joints[j], pixel, joints.confidence[j]});
          }
          if (!p.joints.empty()) per_camera[c].push_back(std::move(p));
        }
        any = any || !per_camera[c].empty();
      }
      if (any) inputs.keypoints[f] = std::move(per_camera);
    }
    if (files == 0)
      throw InputError(keypoints_dir.string(), "", fmt::format("no keypoint file for frames {}..{} of sequence '{}'", first_frame, first_frame + sequence.num_frames - 1, sequence.name));
    VBC_LOG_INFO("{}: {} keypoints ({} frame files for sequence '{}')", keypoints_dir.string(), KeypointModelToString(read.model), files, sequence.name);
  }

  if (!options.markers_file.empty()) {
    const std::vector<CanonicalJointPositions> rows = ReadMarkersInDatabaseWorld(options.markers_file, options.markers_up, db, sequence);
    for (int f = 0; f < sequence.num_frames && first_frame + f < static_cast<int>(rows.size()); ++f) {
      std::vector<MarkerTarget> targets;
      for (int j = 0; j < kNumCanonicalJoints; ++j) {
        if (rows[first_frame + f][j].allFinite()) targets.push_back({actor.canonical_joints[j], rows[first_frame + f][j], 1.0});
      }
      if (!targets.empty()) inputs.markers[f] = std::move(targets);
    }
    if (inputs.markers.empty()) throw InputError(options.markers_file.string(), "", fmt::format("no marker rows for the {} frames of sequence '{}'", sequence.num_frames, sequence.name));
  }
  return inputs;
}

std::vector<CanonicalJointPositions> ReadMarkersInDatabaseWorld(const std::filesystem::path& trc_file,
                                                                const std::string& markers_up, const Database& db,
                                                                const SequenceInfo& sequence) {
  // vbc's own poses: already in the database's world, the sequence's frames by its name; put at
  // the take's frame numbers like the other tools' files.
  if (fs::is_regular_file(trc_file) && trc_file.extension() == ".json") {
    std::vector<CanonicalJointPositions> rows = ReadPosesJson(trc_file, sequence.name);
    CanonicalJointPositions missing;
    missing.fill(Vec3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    rows.insert(rows.begin(), ImportFirstFrame(db, sequence), missing);
    return rows;
  }
  // EasyMocap's keypoints3d/: the calibration's world; one person (id 0, else the first).
  if (fs::is_directory(trc_file)) {
    const Keypoints3dFrames read = ReadKeypoints3dFolder(trc_file);
    const std::vector<KeypointJoint> map = CanonicalKeypointMap(read.model);
    const Mat3d world_from_calibration = WorldFromCalibration(db);
    std::vector<CanonicalJointPositions> rows;
    CanonicalJointPositions missing;
    missing.fill(Vec3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    for (const auto& [frame, people] : read.frames) {
      if (static_cast<int>(rows.size()) <= frame) rows.resize(frame + 1, missing);
      if (people.empty()) continue;
      const auto it = std::find_if(people.begin(), people.end(), [](const Person3d& p) { return p.id == 0; });
      const auto joints = CanonicalJointsOfPerson3d(it != people.end() ? *it : people.front(), map, 0.05);
      for (int j = 0; j < kNumCanonicalJoints; ++j)
        if (joints[j].allFinite()) rows[frame][j] = world_from_calibration * joints[j];
    }
    CheckKeypoints3dProject(rows, db.Cameras(), trc_file.string());
    return rows;
  }
  const MarkerTrack track = ReadTrc(trc_file);
  const std::vector<MarkerJoint> map = CanonicalMarkerMap(track.names);
  if (map.empty()) throw InputError(trc_file.string(), "", "no marker names a joint vbc knows (RHip, LKnee, ...)");
  const Mat3d world_from_calibration = WorldFromCalibration(db);
  const UpAxis up = markers_up == "auto" ? DetectMarkersUp(track, db.Cameras(), world_from_calibration, trc_file.string())
                                         : UpAxisFromString(markers_up);
  std::vector<CanonicalJointPositions> rows;
  rows.reserve(track.frames.size());
  for (const std::vector<Vec3d>& row : track.frames) {
    const auto joints = CanonicalJointsOfMarkers(row, map);
    CanonicalJointPositions out;
    for (int j = 0; j < kNumCanonicalJoints; ++j) {
      out[j] = joints[j].allFinite() ? Vec3d(world_from_calibration * TrcToCalibrationWorld(joints[j], up))
                                     : Vec3d::Constant(std::numeric_limits<double>::quiet_NaN());
    }
    rows.push_back(out);
  }
  return rows;
}

}  // namespace vbc
