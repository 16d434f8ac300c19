#include "vbc/database/db_info.h"

#include <cmath>
#include <functional>
#include <optional>
#include <opencv2/videoio.hpp>
#include <set>

#include "vbc/database/sqlite.h"
#include "vbc/util/exception.h"
#include "vbc/util/sha256.h"

namespace vbc {
namespace fs = std::filesystem;

Json DatabaseInfoJson(const Database& db) {
  Json info;
  info["path"] = db.folder().string();
  info["format_version"] = db.format_version();
  info["cameras"] = db.NumCameras();
  Json names = Json::array();
  for (const Camera& camera : db.Cameras()) names.push_back(camera.name);
  info["camera_names"] = names;
  info["camera_size"] = {db.Cameras()[0].width, db.Cameras()[0].height};
  const std::vector<SequenceInfo> sequences = db.Sequences();
  info["sequences"] = sequences.size();
  int complete = 0;
  Json list = Json::array();
  for (const SequenceInfo& s : sequences) {
    complete += s.complete;
    list.push_back({{"id", s.id},
                    {"name", s.name},
                    {"motion_source", s.motion_source},
                    {"direction_deg", s.direction_deg},
                    {"fps", s.fps},
                    {"num_frames", s.num_frames},
                    {"frames_stored", db.FrameCount(s.id)},
                    {"complete", s.complete}});
  }
  info["complete_sequences"] = complete;
  info["frames"] = db.TotalFrameCount();
  info["frame_views"] = db.TotalFrameViewCount();
  info["images"] = db.TotalFrameViewCount();
  info["tracked"] = db.tracked();
  info["true_poses"] = db.HasTruePoses();
  info["num_facets"] = db.num_facets();
  info["image_format"] = ImageFormatName(db.image_options().format);
  info["actor"] = db.actor_name();
  info["skeleton_joints"] = db.skeleton_joint_names().size();
  info["provenance"] = db.provenance();
  int plates = 0;
  for (const Camera& camera : db.Cameras()) plates += fs::exists(db.folder() / ImageStore::PlateRef(camera.name));
  info["plates"] = plates;
  info["segmented_sequences"] = db.Segmentations().size();
  info["sequence_list"] = list;
  return info;
}

std::string DatabaseInfoText(const Database& db) {
  const Json info = DatabaseInfoJson(db);
  std::string text = fmt::format(
      "database {} (format version {})\n"
      "  actor: {} ({} skeleton joints), {}{}\n"
      "  cameras: {} ({}x{}): {}\n"
      "  sequences: {} ({} complete), frames: {}, images: {} ({}), facets: {}\n"
      "  background plates: {} of {} cameras; sequences segmented (vbc db segment): {}\n",
      info["path"].get<std::string>(), info["format_version"].get<int>(),
      info["actor"].get<std::string>(), info["skeleton_joints"].get<size_t>(),
      db.tracked() ? "tracked" : "untracked", db.HasTruePoses() ? ", true poses kept" : "",
      db.NumCameras(), db.Cameras()[0].width, db.Cameras()[0].height,
      [&] {
        std::string s;
        for (const auto& n : info["camera_names"]) s += (s.empty() ? "" : " ") + n.get<std::string>();
        return s;
      }(),
      info["sequences"].get<size_t>(), info["complete_sequences"].get<int>(),
      info["frames"].get<int64_t>(), info["images"].get<int64_t>(),
      info["image_format"].get<std::string>(), db.num_facets(), info["plates"].get<int>(), db.NumCameras(),
      info["segmented_sequences"].get<size_t>());
  for (const Json& s : info["sequence_list"]) {
    text += fmt::format("  {:>3} {:<24} {:>4}/{:<4} frames {:>5.1f} fps {:>6.1f} deg  {}{}\n",
                        s["id"].get<int>(), s["name"].get<std::string>(),
                        s["frames_stored"].get<int>(), s["num_frames"].get<int>(),
                        s["fps"].get<double>(), s["direction_deg"].get<double>(),
                        s["motion_source"].get<std::string>(),
                        s["complete"].get<bool>() ? "" : "  (incomplete)");
  }
  return text;
}

// ---- Verify ------------------------------------------------------------------------------------

Json VerifyReport::ToJson() const {
  Json list = Json::array();
  for (const VerifyProblem& p : problems) list.push_back({{"file", p.file}, {"what", p.what}});
  return {{"ok", ok()},
          {"num_problems", num_problems},
          {"files_checked", files_checked},
          {"frame_views_checked", frame_views_checked},
          {"problems", list}};
}

std::string VerifyReport::ToText() const {
  std::string text;
  for (const VerifyProblem& p : problems) text += fmt::format("{}: {}\n", p.file, p.what);
  if (num_problems > static_cast<int64_t>(problems.size()))
    text += fmt::format("... and {} more\n", num_problems - static_cast<int64_t>(problems.size()));
  text += ok() ? fmt::format("OK: {} frame-views, {} files checked\n", frame_views_checked,
                             files_checked)
               : fmt::format("{} problem(s); {} frame-views, {} files checked\n", num_problems,
                             frame_views_checked, files_checked);
  return text;
}

namespace {

class Verifier {
 public:
  Verifier(const VerifyOptions& options, VerifyReport* report)
      : options_(options), report_(report) {}

  void Problem(const std::string& file, const std::string& what) {
    ++report_->num_problems;
    if (static_cast<int>(report_->problems.size()) < options_.max_problems)
      report_->problems.push_back({file, what});
  }

  // Runs `check`, turning an InputError into a problem of `file`. Returns false on error.
  template <typename F>
  bool Try(const std::string& file, const F& check) {
    try {
      check();
      return true;
    } catch (const InputError& e) {
      Problem(file, e.what());
      return false;
    }
  }

  void CheckJoints(const std::string& row, const char* what, const JointArrayF& joints) {
    for (const Vec3f& p : joints) {
      if (!p.allFinite()) {
        Problem(row, fmt::format("{} are not finite", what));
        return;
      }
    }
  }

  void CheckPose(const std::string& row, const char* what, const FramePose& pose) {
    CheckJoints(row, what, pose.joints_in_world);
    bool finite = pose.pose.root_translation.allFinite();
    bool unit = true;
    for (const Quatd& q : pose.pose.rotations) {
      finite = finite && q.coeffs().allFinite();
      unit = unit && std::abs(q.norm() - 1.0) < 1e-6;
    }
    if (!finite) Problem(row, fmt::format("{} pose is not finite", what));
    else if (!unit) Problem(row, fmt::format("{} pose has non-unit quaternions", what));
  }

  void CheckFile(const fs::path& file, const std::function<void()>& decode) {
    ++report_->files_checked;
    if (!fs::exists(file)) {
      Problem(file.string(), "file is missing");
      return;
    }
    if (options_.decode_images) Try(file.string(), decode);
  }

 private:
  const VerifyOptions& options_;
  VerifyReport* report_;
};

// The actor file: present, with the SHA-256 the catalog records (every capture and tracking since
// issue 26). A database made before that has no digest, but when it is tracked its poses and
// visibility are of the file, and retrieval reads it: present.
void CheckActorFile(const Database& db, Verifier* v) {
  const fs::path actor = db.folder() / kDatabaseActorFileName;
  if (db.actor_digest().empty()) {
    if (db.tracked() && !fs::exists(actor))
      v->Problem(actor.string(), "actor file is missing (the database is tracked: its poses and visibility are of it, and retrieval reads it)");
    return;
  }
  if (!fs::exists(actor)) {
    v->Problem(actor.string(), "actor file is missing (the catalog's poses and visibility are of it)");
    return;
  }
  v->Try(actor.string(), [&] {
    const std::string digest = FileSha256Hex(actor);
    if (digest != db.actor_digest())
      v->Problem(actor.string(), fmt::format("SHA-256 {} is not the catalog's {}: the actor file was replaced",
                                             digest, db.actor_digest()));
  });
}

// Files under images/, masks/ and videos/ that no frame-view refers to: left by an interrupted
// write (the frame whose rows were never committed, temporaries) or put there by hand.
void CheckUnlistedFiles(const fs::path& folder, const std::set<std::string>& listed, Verifier* v) {
  for (const char* kind : {"images", "masks", "videos"}) {
    int64_t unlisted = 0;
    std::string example;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(folder / kind, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
      if (!it->is_regular_file()) continue;
      const std::string ref = it->path().lexically_relative(folder).generic_string();
      if (listed.count(ref)) continue;
      if (unlisted++ == 0) example = it->path().string();
    }
    if (unlisted > 0)
      v->Problem((folder / kind).string(),
                 fmt::format("{} file(s) the catalog does not list (e.g. {}): left by an interrupted write; rerun "
                             "it to finish, or remove them",
                             unlisted, example));
  }
}

}  // namespace

VerifyReport VerifyDatabase(const fs::path& folder, const VerifyOptions& options) {
  VerifyReport report;
  Verifier v(options, &report);
  const std::string catalog = (folder / kCatalogFileName).string();
  std::optional<Database> opened;
  if (!v.Try(catalog, [&] { opened.emplace(Database::Open(folder, /*read_only=*/true)); })) {
    return report;
  }
  const Database& db = *opened;
  const int num_cameras = db.NumCameras();

  std::vector<SequenceInfo> sequences;
  if (!v.Try(catalog, [&] { sequences = db.Sequences(); })) return report;
  for (const SequenceInfo& seq : sequences) {
    const std::string seq_place = fmt::format("{}: sequence '{}'", catalog, seq.name);
    const std::vector<int> frames = db.CompletedFrames(seq.id);
    if (seq.complete && static_cast<int>(frames.size()) != seq.num_frames)
      v.Problem(seq_place, fmt::format("complete sequence has {} of {} frames", frames.size(),
                                       seq.num_frames));
    if (!seq.complete)
      v.Problem(seq_place, fmt::format("is incomplete ({} of {} frames stored): an interrupted capture or "
                                       "import; rerun the same command to finish it",
                                       frames.size(), seq.num_frames));
    std::set<std::string> videos_checked;
    for (const int frame : frames) {
      const std::string frame_place = fmt::format("{} frame {}", seq_place, frame);
      if (frame < 0 || frame >= seq.num_frames)
        v.Problem(frame_place, fmt::format("frame index outside 0..{}", seq.num_frames - 1));
      // Poses.
      v.Try(frame_place, [&] {
        const std::optional<FramePose> tracked = db.LoadFramePose(seq.id, frame, PoseKind::kTracked);
        if (db.tracked() && !tracked) v.Problem(frame_place, "tracked pose is missing");
        if (!db.tracked() && tracked) v.Problem(frame_place, "untracked database stores a pose");
        if (tracked) v.CheckPose(frame_place, "tracked", *tracked);
        if (const auto truth = db.LoadFramePose(seq.id, frame, PoseKind::kTrue))
          v.CheckPose(frame_place, "true", *truth);
      });
      // Views.
      for (int c = 0; c < num_cameras; ++c) {
        const Camera& camera = db.Cameras()[c];
        const std::string view_place = fmt::format("{} camera '{}'", frame_place, camera.name);
        FrameViewRecord record;
        if (!v.Try(view_place, [&] { record = db.LoadFrameView(seq.id, frame, c); })) continue;
        ++report.frame_views_checked;
        if (db.tracked() && !record.registered)
          v.Problem(view_place, "registered joints and camera centre are missing");
        if (record.registered) {
          v.CheckJoints(view_place, "registered joints", record.registered->joints);
          if (!record.registered->camera_center.allFinite())
            v.Problem(view_place, "registered camera centre is not finite");
        }
        // Files.
        const fs::path image_file = db.folder() / record.image_ref;
        const bool is_video = ImageStore::IsVideoRef(record.image_ref);
        if (!is_video) {
          v.CheckFile(image_file, [&] {
            db.images().ReadImage(record.image_ref, frame, camera.width, camera.height);
          });
        } else if (seq.complete && videos_checked.insert(record.image_ref).second) {
          // One check per video: present, decodable, enough frames, the camera's size.
          v.CheckFile(image_file, [&] {
            cv::VideoCapture capture(image_file.string(), cv::CAP_FFMPEG);
            if (!capture.isOpened()) throw InputError(image_file.string(), "", "cannot be decoded as a video");
            const int count = static_cast<int>(capture.get(cv::CAP_PROP_FRAME_COUNT));
            if (count < seq.num_frames)
              throw InputError(image_file.string(), "",
                               fmt::format("video has {} frames, the sequence {}", count,
                                           seq.num_frames));
            cv::Mat first;
            if (!capture.read(first) || first.empty())
              throw InputError(image_file.string(), "", "first frame cannot be decoded");
            if (first.cols < camera.width || first.cols > camera.width + 1 ||
                first.rows < camera.height || first.rows > camera.height + 1)
              throw InputError(image_file.string(), "",
                               fmt::format("video is {}x{}, the camera's size is {}x{}",
                                           first.cols, first.rows, camera.width, camera.height));
          });
        }
        v.CheckFile(db.folder() / record.mask_ref, [&] {
          db.images().ReadMask(record.mask_ref, camera.width, camera.height);
        });
      }
    }
  }

  // Background plates (optional): decodable, the camera's size.
  for (int c = 0; c < num_cameras; ++c) {
    const fs::path plate = db.folder() / ImageStore::PlateRef(db.Cameras()[c].name);
    if (fs::exists(plate)) v.CheckFile(plate, [&] { db.ReadPlate(c); });
  }

  CheckActorFile(db, &v);
  std::set<std::string> listed;  // the files every frame_views row refers to (whatever its blobs)
  v.Try(catalog, [&] {
    SqliteConnection sql(catalog, /*read_only=*/true);
    SqliteStatement& s = sql.Prepare("SELECT image_ref, mask_ref FROM frame_views");
    while (s.Step()) listed.insert({s.Text(0), s.Text(1)});
  });
  CheckUnlistedFiles(db.folder(), listed, &v);

  // Rows whose reference names no row (a deleted sequences row hides its frames from the checks
  // above).
  std::vector<std::string> dangling;
  if (v.Try(catalog, [&] { dangling = db.DanglingRows(); }))
    for (const std::string& rows : dangling) v.Problem(catalog, rows);

  // Rows that belong to no frame.
  const int64_t views = db.TotalFrameViewCount();
  if (views != db.TotalFrameCount() * num_cameras)
    v.Problem(catalog, fmt::format("{} frame-views for {} frames of {} cameras", views,
                                   db.TotalFrameCount(), num_cameras));
  return report;
}

}  // namespace vbc
