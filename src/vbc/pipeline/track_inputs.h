// The user's extra tracking inputs for `vbc track`: OpenPose-style 2D keypoints per camera and
// frame, and 3D markers (TRC), mapped onto the actor's canonical joints.
#pragma once

#include <filesystem>
#include <map>
#include <vector>

#include "vbc/body/actor.h"
#include "vbc/camera/camera.h"
#include "vbc/database/registration.h"
#include "vbc/tracking/frame_tracker.h"

namespace vbc {

class Database;
struct SequenceInfo;
struct TrackDatabaseOptions;

struct TrackInputs {
  // Per frame: keypoint candidates per camera (several people each), and marker targets.
  struct Person {
    std::vector<PointTarget> joints;  // camera and skeleton joint set
  };
  std::map<int, std::vector<std::vector<Person>>> keypoints;  // frame -> camera -> people
  std::map<int, std::vector<MarkerTarget>> markers;           // frame -> markers

  // Adds frame `frame`'s keypoints (one person per camera: the one the mask supports best) and
  // markers to `observation`.
  void AddTo(const FrameTracker& tracker, int frame, FrameObservation* observation) const;
};

// The scale TrackerOptions::image_scale means for these cameras: itself, or for 0 (auto) the
// largest that keeps every camera's largest side within TrackerOptions::kAutoImageSide (at most 1).
double ResolvedImageScale(const std::vector<Camera>& cameras, double image_scale);

// The cameras as the tracker sees them: each scaled to `image_scale` of its size
// (TrackerOptions::image_scale, resolved by ResolvedImageScale; the same cameras at 1).
std::vector<Camera> TrackingCameras(const std::vector<Camera>& cameras, double image_scale);

// One time step of a sequence as the tracker reads it (at TrackerOptions::image_scale): every camera's mask as distance fields
// (a mask covering nearly the whole image is no segmentation and is left out, as an empty one)
// and, when the options follow optical flow, its grey image. `unsegmented` (may be null) counts
// the masks left out for covering the image.
FrameObservation ReadTrackObservation(const Database& database, int sequence_id, int frame,
                                      const TrackerOptions& options, int* unsegmented = nullptr);

// Another tool's 3D poses as canonical joints in the database's world, indexed by frame (metres;
// NaN where a marker is missing):
//  - a TRC file: the TRC's Y-up axes undone for the calibration's up (`markers_up` auto, y or z;
//    auto = the one under which more markers project into the images), then the turn `vbc db
//    import` gave the calibration's world (meta.provenance import.world_from_calibration);
//  - an EasyMocap keypoints3d/ folder (tracking/keypoints3d_io.h): the person with id 0 (else the
//    first), in the calibration's world, turned likewise;
//  - a vbc poses .json (`vbc db poses`, pipeline/pose_export.h): already the database's world;
//    the file's sequence named like `sequence`, else its only one (InputError naming the file's
//    sequences otherwise), placed at the take's frame numbers (ImportFirstFrame).
std::vector<CanonicalJointPositions> ReadMarkersInDatabaseWorld(const std::filesystem::path& trc_file,
                                                                const std::string& markers_up,
                                                                const Database& database,
                                                                const SequenceInfo& sequence);

// For the one sequence of `database` the options track (InputError when there are several).
TrackInputs LoadTrackInputs(const TrackDatabaseOptions& options, const Actor& actor,
                            const Database& database);

}  // namespace vbc
