#include "vbc/pipeline/tracking_overlay.h"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vbc/actor/actor_gltf.h"
#include "vbc/database/catalog.h"
#include "vbc/motion/resample.h"
#include "vbc/pipeline/silhouette.h"
#include "vbc/raster/rasterizer.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/output_folder.h"

namespace vbc {
namespace fs = std::filesystem;

void OverlayOptions::Check() const {
  if (tile_height < 32 || tile_height > 4096) VBC_THROW_INPUT("--tile-height {} must be in 32..4096", tile_height);
}

cv::Mat DrawPoseOverlay(const Actor& actor, const Camera& camera, const cv::Mat& image, const Pose& pose,
                        cv::Rect* box) {
  const cv::Mat silhouette = RenderSilhouette(actor, camera, pose);
  if (box != nullptr) *box = cv::boundingRect(silhouette);
  cv::Mat out = image.clone();
  cv::Mat tint(out.size(), CV_8UC3, cv::Scalar(255, 160, 0));
  cv::Mat blended;
  cv::addWeighted(out, 0.6, tint, 0.4, 0, blended);
  blended.copyTo(out, silhouette);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(silhouette, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const int thickness = std::max(1, image.rows / 400);
  cv::drawContours(out, contours, -1, cv::Scalar(0, 255, 255), thickness, cv::LINE_AA);
  const std::vector<Rigid3d> world = ForwardKinematics(actor.skeleton, pose);
  for (int c = 0; c < kNumCanonicalJoints; ++c) {
    Vec2d p;
    if (camera.Project(world[actor.canonical_joints[c]].translation(), &p))
      cv::circle(out, cv::Point(static_cast<int>(p.x()), static_cast<int>(p.y())), 2 * thickness + 1, cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_AA);
  }
  return out;
}

std::vector<fs::path> WriteTrackingOverlays(const OverlayOptions& options, const fs::path& database,
                                            const fs::path& output) {
  options.Check();
  CheckOutsideInputs(output, {database});  // the overlays never go into the database they draw
  const Database db = Database::Open(database, /*read_only=*/true);
  const fs::path actor_path = database / kDatabaseActorFileName;
  // True poses are of the filmed actor's skeleton, kept apart when the database was tracked with
  // another actor (whose skeleton the catalog then holds).
  if (options.true_pose && fs::exists(database / kDatabaseCapturedActorFileName))
    throw InputError(database.string(), "--true",
                     fmt::format("the database is tracked with another actor than it was filmed with ({}); its true "
                                 "poses are of that actor's skeleton and cannot be drawn with the tracked one",
                                 kDatabaseCapturedActorFileName));
  if (!fs::exists(actor_path)) throw InputError(database.string(), "", "has no actor.glb to draw");
  const Actor actor = LoadActor(actor_path);
  const std::vector<SequenceInfo> sequences = db.Sequences();
  if (sequences.empty()) throw InputError(database.string(), "", "database has no sequences");
  const SequenceInfo* sequence = &sequences.front();
  if (!options.sequence.empty()) {
    sequence = nullptr;
    for (const SequenceInfo& s : sequences) {
      if (s.name == options.sequence) sequence = &s;
    }
    if (sequence == nullptr) throw InputError(database.string(), "", "--sequence: no sequence '" + options.sequence + "'");
  }
  std::vector<int> frames;
  if (!options.frames.empty()) {
    FrameRange range = ParseFrameRange(options.frames, "--frames");
    if (range.end < 0) range.end = sequence->num_frames;
    for (int f = range.begin; f < range.end; f += range.step) frames.push_back(f);
  } else {
    for (int i = 0; i < 4; ++i) frames.push_back(i * (sequence->num_frames - 1) / 3);
  }
  const PoseKind kind = options.true_pose ? PoseKind::kTrue : PoseKind::kTracked;
  if (options.true_pose && actor.skeleton.joint_names != db.skeleton_joint_names())
    throw InputError(database.string(), "", "true poses are of the captured actor's skeleton, not the tracked one");
  fs::create_directories(output);
  std::vector<fs::path> written;
  for (int f : frames) {
    if (f < 0 || f >= sequence->num_frames)
      throw InputError(database.string(), "", fmt::format("--frames: frame {} outside 0..{} of '{}'", f, sequence->num_frames - 1, sequence->name));
    const std::optional<FramePose> pose = db.LoadFramePose(sequence->id, f, kind);
    if (!pose) throw InputError(database.string(), fmt::format("sequence '{}' frame {}", sequence->name, f), options.true_pose ? "no true pose" : "not tracked");
    std::vector<cv::Mat> tiles;
    for (int c = 0; c < db.NumCameras(); ++c) {
      cv::Rect box;
      cv::Mat drawn = DrawPoseOverlay(actor, db.Cameras()[c], db.ReadImage(sequence->id, f, c), pose->pose, &box);
      if (!options.full_frame && box.area() > 0) {
        // Zoom onto the mesh: its box grown by a fifth, 3:4 (width:height), inside the image.
        const int h = std::min(drawn.rows, static_cast<int>(std::max(box.height, box.width * 4 / 3) * 1.2) + 8);
        const int w = std::min(drawn.cols, h * 3 / 4);
        const int x0 = std::clamp(box.x + box.width / 2 - w / 2, 0, drawn.cols - w);
        const int y0 = std::clamp(box.y + box.height / 2 - h / 2, 0, drawn.rows - h);
        drawn = drawn(cv::Rect(x0, y0, w, h)).clone();
      }
      cv::Mat tile;
      const double scale = static_cast<double>(options.tile_height) / drawn.rows;
      cv::resize(drawn, tile, cv::Size(std::max(1, static_cast<int>(drawn.cols * scale)), options.tile_height), 0, 0, cv::INTER_AREA);
      cv::putText(tile, db.Cameras()[c].name, cv::Point(8, 24), cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
      tiles.push_back(tile);
    }
    cv::Mat row;
    cv::hconcat(tiles, row);
    const fs::path path = output / fmt::format("{}_frame_{:06d}.png", sequence->name, f);
    std::vector<uchar> png;
    if (!cv::imencode(".png", row, png)) throw InputError(path.string(), "", "cannot encode the overlay as PNG");
    WriteBytesAtomically(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    written.push_back(path);
  }
  return written;
}

}  // namespace vbc
