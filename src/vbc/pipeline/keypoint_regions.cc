#include "vbc/pipeline/keypoint_regions.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "vbc/database/catalog.h"
#include "vbc/pipeline/stored_keypoints.h"
#include "vbc/util/logging.h"

namespace vbc {

namespace {

using C = CanonicalJoint;
// The bones drawn as capsules, between canonical joints.
constexpr std::pair<C, C> kBones[] = {
    {C::kNeck, C::kPelvis},          {C::kNeck, C::kLeftShoulder},   {C::kNeck, C::kRightShoulder},
    {C::kLeftShoulder, C::kLeftElbow}, {C::kLeftElbow, C::kLeftWrist}, {C::kRightShoulder, C::kRightElbow},
    {C::kRightElbow, C::kRightWrist}, {C::kPelvis, C::kLeftHip},      {C::kPelvis, C::kRightHip},
    {C::kLeftHip, C::kLeftKnee},     {C::kLeftKnee, C::kLeftAnkle},  {C::kRightHip, C::kRightKnee},
    {C::kRightKnee, C::kRightAnkle}, {C::kLeftShoulder, C::kLeftHip}, {C::kRightShoulder, C::kRightHip},
};

// Keypoints far outside the image (a detector's stray point) are drawn at a bounded distance, and
// radii stay within OpenCV's limits.
constexpr double kMaxPixel = 1e5;
cv::Point ToPoint(const Vec2d& p) {
  return cv::Point(static_cast<int>(std::lround(std::clamp(p.x(), -kMaxPixel, kMaxPixel))),
                   static_cast<int>(std::lround(std::clamp(p.y(), -kMaxPixel, kMaxPixel))));
}
int Radius(double fraction, double scale, const cv::Mat& image) {
  return static_cast<int>(std::clamp(std::lround(fraction * scale), 0L, static_cast<long>(std::max(image.cols, image.rows))));
}

// A person's size in the image: the torso, else a third of the keypoints' box diagonal; 0 when
// nothing is confident.
double PersonScale(const KeypointRegionOptions& options, const PersonKeypoints& person, const CanonicalJointPixels& joints) {
  const auto has = [&](C j) { return joints.confidence[static_cast<int>(j)] >= options.min_confidence; };
  const auto at = [&](C j) { return joints.pixel[static_cast<int>(j)]; };
  if (has(C::kNeck) && has(C::kPelvis) && (at(C::kNeck) - at(C::kPelvis)).norm() > 0) return (at(C::kNeck) - at(C::kPelvis)).norm();
  Vec2d lo(1e30, 1e30), hi(-1e30, -1e30);
  for (const Vec3d& p : person.points) {
    if (p.z() < options.min_confidence) continue;
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  }
  return lo.x() > hi.x() ? 0 : (hi - lo).norm() / 3;
}

// Capsules of `radius` along the bones whose two joints have at least `min_confidence`; the
// trunk's sides (shoulder to hip) only when `trunk_sides` (they are the body's outline, not
// inside it).
void DrawBones(const CanonicalJointPixels& joints, double min_confidence, int radius, bool trunk_sides, cv::Mat* image) {
  const auto has = [&](C j) { return joints.confidence[static_cast<int>(j)] >= min_confidence; };
  const auto at = [&](C j) { return joints.pixel[static_cast<int>(j)]; };
  for (const auto& [a, b] : kBones) {
    const bool side = (a == C::kLeftShoulder || a == C::kRightShoulder) && (b == C::kLeftHip || b == C::kRightHip);
    if ((trunk_sides || !side) && has(a) && has(b)) cv::line(*image, ToPoint(at(a)), ToPoint(at(b)), cv::Scalar(255), 2 * radius, cv::LINE_8);
  }
}

void DrawPerson(const KeypointRegionOptions& options, const PersonKeypoints& person, const std::vector<KeypointJoint>& map,
                cv::Mat* region) {
  const CanonicalJointPixels joints = CanonicalJointsOfPerson(person, map);
  const double scale = PersonScale(options, person, joints);
  if (!(scale > 0)) return;
  const int radius = std::max(1, Radius(options.radius, scale, *region));
  DrawBones(joints, options.min_confidence, radius, /*trunk_sides=*/true, region);
  for (const Vec3d& p : person.points) {
    if (p.z() >= options.min_confidence) cv::circle(*region, ToPoint(p.head<2>()), radius, cv::Scalar(255), cv::FILLED);
  }
  const int hand = std::max(1, Radius(options.hand_radius, scale, *region));
  for (C wrist : {C::kLeftWrist, C::kRightWrist}) {
    if (joints.confidence[static_cast<int>(wrist)] >= options.min_confidence)
      cv::circle(*region, ToPoint(joints.pixel[static_cast<int>(wrist)]), hand, cv::Scalar(255), cv::FILLED);
  }
}

// The bones the sure part of the prior follows: capsules along the confident ones.
void DrawSure(const KeypointRegionOptions& options, const PersonKeypoints& person, const std::vector<KeypointJoint>& map,
              cv::Mat* sure) {
  const CanonicalJointPixels joints = CanonicalJointsOfPerson(person, map);
  const int radius = Radius(options.sure_radius, PersonScale(options, person, joints), *sure);
  if (radius >= 1) DrawBones(joints, options.sure_confidence, radius, /*trunk_sides=*/false, sure);
}

// Mean distance of two people's joints confident in both, px; infinity when they share none.
double JointDistance(const CanonicalJointPixels& a, const CanonicalJointPixels& b, double min_confidence) {
  double sum = 0;
  int n = 0;
  for (int j = 0; j < kNumCanonicalJoints; ++j) {
    if (a.confidence[j] < min_confidence || b.confidence[j] < min_confidence) continue;
    sum += (a.pixel[j] - b.pixel[j]).norm();
    ++n;
  }
  return n > 0 ? sum / n : std::numeric_limits<double>::infinity();
}

}  // namespace

std::optional<KeypointRegions> KeypointRegions::Load(const Database& db, const SequenceInfo& sequence,
                                                     const KeypointRegionOptions& options) {
  const std::filesystem::path folder = StoredKeypoints(db.folder(), sequence.name);
  if (folder.empty()) return std::nullopt;
  std::vector<std::string> names;
  KeypointRegions regions;
  regions.options_ = options;
  for (const Camera& c : db.Cameras()) {
    names.push_back(c.name);
    regions.sizes_.emplace_back(c.width, c.height);
  }
  KeypointFrames read = ReadKeypointFolder(folder, names, KeypointModel::kAuto);
  regions.frames_ = std::move(read.frames);
  regions.map_ = CanonicalKeypointMap(read.model);
  regions.first_frame_ = ImportFirstFrame(db, sequence);
  // The actor per camera: the most confident person first, then whoever is nearest him.
  regions.actor_.resize(regions.frames_.size());
  for (size_t c = 0; c < regions.frames_.size(); ++c) {
    std::optional<CanonicalJointPixels> last;
    for (const auto& [frame, people] : regions.frames_[c]) {
      int chosen = -1;
      if (last) {
        double best = std::numeric_limits<double>::infinity();
        for (size_t p = 0; p < people.size(); ++p) {
          const double d = JointDistance(*last, CanonicalJointsOfPerson(people[p], regions.map_), options.min_confidence);
          if (d < best) {
            best = d;
            chosen = static_cast<int>(p);
          }
        }
      }
      if (chosen < 0) chosen = MostConfidentPerson(people);
      if (chosen < 0) continue;
      regions.actor_[c][frame] = chosen;
      last = CanonicalJointsOfPerson(people[chosen], regions.map_);
    }
  }
  return regions;
}

cv::Mat KeypointRegions::People(int frame, int camera) const {
  cv::Mat region(sizes_[camera], CV_8UC1, cv::Scalar(0));
  const auto it = frames_[camera].find(first_frame_ + frame);
  if (it == frames_[camera].end()) return region;
  for (const PersonKeypoints& person : it->second) DrawPerson(options_, person, map_, &region);
  return region;
}

std::optional<ShapePrior> KeypointRegions::ActorPrior(int frame, int camera, const cv::Mat& unknown_plate) const {
  const auto it = actor_[camera].find(first_frame_ + frame);
  if (it == actor_[camera].end()) return std::nullopt;
  const PersonKeypoints& person = frames_[camera].at(first_frame_ + frame)[it->second];
  ShapePrior prior;
  prior.possible = cv::Mat::zeros(sizes_[camera], CV_8UC1);
  prior.sure = cv::Mat::zeros(sizes_[camera], CV_8UC1);
  DrawPerson(options_, person, map_, &prior.possible);
  DrawSure(options_, person, map_, &prior.sure);
  prior.sure &= prior.possible;
  if (cv::countNonZero(prior.possible) == 0) return std::nullopt;
  prior.unknown_plate = unknown_plate;
  return prior;
}

}  // namespace vbc
