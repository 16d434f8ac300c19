#include <cmath>
#include <cstring>
#include <tbb/task_arena.h>

#include "vbc/database/catalog.h"
#include "vbc/database/catalog_impl.h"
#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"

namespace vbc {

// ---- Frames ------------------------------------------------------------------------------------

void Database::WriteFrame(int sequence_id, const FrameInput& input) {
  std::lock_guard lock(impl_->mutex);
  Impl& impl = *impl_;
  impl.RequireWritable();
  const SequenceInfo info = impl.GetSequence(sequence_id);
  const std::string where = fmt::format("sequence '{}' frame {}", info.name, input.frame);

  // Validate everything before writing anything.
  auto bad = [&](const std::string& problem) { throw InputError(impl.folder.string(), where, problem); };
  if (input.frame < 0 || input.frame >= info.num_frames)
    bad(fmt::format("frame index out of range 0..{}", info.num_frames - 1));
  if (static_cast<int>(input.views.size()) != NumCameras())
    bad(fmt::format("{} views given, the database has {} cameras", input.views.size(),
                    NumCameras()));
  const int num_joints = static_cast<int>(impl.joint_names.size());
  if (impl.tracked != input.tracked.has_value())
    bad(impl.tracked ? "a tracked database needs the tracked pose of every frame"
                     : "an untracked database stores no tracked poses");
  for (const std::optional<FramePose>* pose : {&input.tracked, &input.truth}) {
    if (!pose->has_value()) continue;
    if (static_cast<int>((*pose)->pose.rotations.size()) != num_joints)
      bad(fmt::format("pose has {} joint rotations, the skeleton has {} joints",
                      (*pose)->pose.rotations.size(), num_joints));
    if (!AllFinite((*pose)->joints_in_world) || !(*pose)->pose.root_translation.allFinite())
      bad("pose is not finite");
  }
  for (int c = 0; c < NumCameras(); ++c) {
    const FrameViewInput& view = input.views[c];
    const Camera& camera = impl.cameras[c];
    const std::string cam = fmt::format("camera '{}': ", camera.name);
    if (view.image.type() != CV_8UC3 || view.image.cols != camera.width ||
        view.image.rows != camera.height)
      bad(cam + fmt::format("image must be 8-bit BGR {}x{}, got {}x{} type {}", camera.width,
                            camera.height, view.image.cols, view.image.rows, view.image.type()));
    if (view.mask.type() != CV_8UC1 || view.mask.cols != camera.width ||
        view.mask.rows != camera.height)
      bad(cam + fmt::format("mask must be 8-bit single channel {}x{}", camera.width,
                            camera.height));
    if (impl.tracked != view.registered.has_value())
      bad(cam + (impl.tracked ? "registered joints and camera centre are required"
                              : "an untracked database stores no registration"));
    if (view.registered &&
        (!AllFinite(view.registered->joints) || !view.registered->camera_center.allFinite()))
      bad(cam + "registered values are not finite");
    if (view.visible_facets.num_facets != impl.num_facets)
      bad(cam + fmt::format("visibility has {} facets, the database {}",
                            view.visible_facets.num_facets, impl.num_facets));
  }

  // Files first (atomically), then the rows that reference them.
  // PNG/JPEG images and masks are encoded and written in parallel; mp4 frames in camera order.
  std::vector<std::pair<std::string, std::string>> refs(NumCameras());
  const bool video = impl.image_options.format == ImageFormat::kMp4;
  // Isolated: while waiting, this thread (which holds the mutex) must not pick up a caller's
  // outer TBB task that would re-enter WriteFrame.
  tbb::this_task_arena::isolate([&] {
    ParallelFor(NumCameras(), [&](int64_t c) {
      const std::string& cam = impl.cameras[c].name;
      if (!video) {
        refs[c].first =
            impl.store->WriteImage(info.name, cam, input.frame, info.fps, input.views[c].image);
      }
      refs[c].second = impl.store->WriteMask(info.name, cam, input.frame, input.views[c].mask);
    });
  });
  if (video) {
    for (int c = 0; c < NumCameras(); ++c) {
      refs[c].first = impl.store->WriteImage(info.name, impl.cameras[c].name, input.frame,
                                             info.fps, input.views[c].image);
    }
  }

  SqliteConnection& sql = *impl.sql;
  std::optional<SqliteTransaction> own;
  if (!sql.InTransaction()) own.emplace(&sql);
  {
    SqliteStatement& s = sql.Prepare(
        "INSERT OR REPLACE INTO frames (sequence_id, frame_index, joints, pose) "
        "VALUES (?, ?, ?, ?)");
    s.Bind(1, sequence_id).Bind(2, input.frame);
    if (input.tracked) {
      s.BindBlob(3, EncodeJoints(input.tracked->joints_in_world));
      s.BindBlob(4, EncodePose(input.tracked->pose));
    } else {
      s.BindNull(3).BindNull(4);
    }
    s.Run();
  }
  sql.Prepare("DELETE FROM true_poses WHERE sequence_id = ? AND frame_index = ?")
      .Bind(1, sequence_id)
      .Bind(2, input.frame)
      .Run();
  if (input.truth) {
    sql.Prepare(
           "INSERT INTO true_poses (sequence_id, frame_index, joints, pose) VALUES (?, ?, ?, ?)")
        .Bind(1, sequence_id)
        .Bind(2, input.frame)
        .BindBlob(3, EncodeJoints(input.truth->joints_in_world))
        .BindBlob(4, EncodePose(input.truth->pose))
        .Run();
  }
  for (int c = 0; c < NumCameras(); ++c) {
    const FrameViewInput& view = input.views[c];
    SqliteStatement& s = sql.Prepare(
        "INSERT OR REPLACE INTO frame_views (sequence_id, frame_index, camera_index, image_ref, "
        "mask_ref, registered_joints, registered_camera_center, visibility) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    s.Bind(1, sequence_id).Bind(2, input.frame).Bind(3, c).Bind(4, refs[c].first).Bind(5,
                                                                                      refs[c].second);
    if (view.registered) {
      s.BindBlob(6, EncodeJoints(view.registered->joints));
      s.BindBlob(7, EncodeCenter(view.registered->camera_center));
    } else {
      s.BindNull(6).BindNull(7);
    }
    if (impl.num_facets > 0) {
      s.BindBlob(8, EncodeVisibility(view.visible_facets));
    } else {
      s.BindNull(8);
    }
    s.Run();
  }
  if (own) own->Commit();
}

bool Database::HasFrame(int sequence_id, int frame) const {
  std::lock_guard lock(impl_->mutex);
  SqliteStatement& s =
      impl_->sql->Prepare("SELECT 1 FROM frames WHERE sequence_id = ? AND frame_index = ?");
  s.Bind(1, sequence_id).Bind(2, frame);
  const bool found = s.Step();
  s.Reset();
  return found;
}

std::vector<int> Database::CompletedFrames(int sequence_id) const {
  std::lock_guard lock(impl_->mutex);
  SqliteStatement& s = impl_->sql->Prepare(
      "SELECT frame_index FROM frames WHERE sequence_id = ? ORDER BY frame_index");
  s.Bind(1, sequence_id);
  std::vector<int> frames;
  while (s.Step()) frames.push_back(static_cast<int>(s.Int(0)));
  return frames;
}

int Database::FrameCount(int sequence_id) const {
  std::lock_guard lock(impl_->mutex);
  SqliteStatement& s =
      impl_->sql->Prepare("SELECT COUNT(*) FROM frames WHERE sequence_id = ?");
  s.Bind(1, sequence_id);
  s.Step();
  const int count = static_cast<int>(s.Int(0));
  s.Reset();
  return count;
}

namespace {
int64_t CountRows(SqliteConnection& sql, const std::string& table_and_condition) {
  SqliteStatement& s = sql.Prepare(fmt::format("SELECT COUNT(*) FROM {}", table_and_condition));
  s.Step();
  const int64_t count = s.Int(0);
  s.Reset();
  return count;
}
}  // namespace

std::vector<std::string> Database::DanglingRows() const {
  std::lock_guard lock(impl_->mutex);
  // Each check: the rows of a table whose reference names no row of the table it refers to.
  static const std::pair<const char*, const char*> kChecks[] = {
      {"frames row(s) of no sequence", "frames WHERE sequence_id NOT IN (SELECT sequence_id FROM sequences)"},
      {"true_poses row(s) of no sequence", "true_poses WHERE sequence_id NOT IN (SELECT sequence_id FROM sequences)"},
      {"true_poses row(s) of no frame",
       "true_poses t WHERE NOT EXISTS (SELECT 1 FROM frames f WHERE f.sequence_id = t.sequence_id AND "
       "f.frame_index = t.frame_index)"},
      {"frame_views row(s) of no frame",
       "frame_views v WHERE NOT EXISTS (SELECT 1 FROM frames f WHERE f.sequence_id = v.sequence_id AND "
       "f.frame_index = v.frame_index)"},
      {"frame_views row(s) of no camera", "frame_views WHERE camera_index NOT IN (SELECT camera_index FROM cameras)"},
      // Tables written by vbc track and vbc db segment (absent until then).
      {"tracking_sequences row(s) of no sequence",
       "tracking_sequences WHERE sequence_id NOT IN (SELECT sequence_id FROM sequences)"},
      {"tracking_frames row(s) of no frame",
       "tracking_frames t WHERE NOT EXISTS (SELECT 1 FROM frames f WHERE f.sequence_id = t.sequence_id AND "
       "f.frame_index = t.frame_index)"},
      {"segmentation_sequences row(s) of no sequence",
       "segmentation_sequences WHERE sequence_id NOT IN (SELECT sequence_id FROM sequences)"}};
  std::vector<std::string> problems;
  for (const auto& [what, rows] : kChecks) {
    const std::string table = std::string(rows).substr(0, std::string(rows).find(' '));
    if (!impl_->sql->TableExists(table)) continue;
    if (const int64_t n = CountRows(*impl_->sql, rows); n > 0) problems.push_back(fmt::format("{} {}", n, what));
  }
  return problems;
}

int64_t Database::TotalFrameCount() const {
  std::lock_guard lock(impl_->mutex);
  return CountRows(*impl_->sql, "frames");
}

int64_t Database::TotalFrameViewCount() const {
  std::lock_guard lock(impl_->mutex);
  return CountRows(*impl_->sql, "frame_views");
}

bool Database::HasTruePoses() const {
  std::lock_guard lock(impl_->mutex);
  return CountRows(*impl_->sql, "true_poses") > 0;
}

std::optional<FramePose> Database::LoadFramePose(int sequence_id, int frame, PoseKind kind) const {
  std::lock_guard lock(impl_->mutex);
  const std::string place = RowPlace(sequence_id, frame);
  if (!HasFrame(sequence_id, frame)) throw InputError(impl_->catalog, place, "no such frame");
  const char* table = kind == PoseKind::kTracked ? "frames" : "true_poses";
  SqliteStatement& s = impl_->sql->Prepare(fmt::format(
      "SELECT joints, pose FROM {} WHERE sequence_id = ? AND frame_index = ?", table));
  s.Bind(1, sequence_id).Bind(2, frame);
  std::optional<FramePose> pose;
  if (s.Step() && !s.IsNull(0) && !s.IsNull(1)) {
    const std::string where = fmt::format("{}: {} {}", impl_->catalog, table, place);
    pose.emplace();
    pose->joints_in_world = DecodeJoints(s.Blob(0), where);
    pose->pose = DecodePose(s.Blob(1), static_cast<int>(impl_->joint_names.size()), where);
  }
  s.Reset();
  return pose;
}

FrameViewRecord Database::LoadFrameView(int sequence_id, int frame, int camera) const {
  std::lock_guard lock(impl_->mutex);
  SqliteStatement& s = impl_->sql->Prepare(
      "SELECT image_ref, mask_ref, registered_joints, registered_camera_center, visibility "
      "FROM frame_views WHERE sequence_id = ? AND frame_index = ? AND camera_index = ?");
  s.Bind(1, sequence_id).Bind(2, frame).Bind(3, camera);
  const std::string place = RowPlace(sequence_id, frame, camera);
  if (!s.Step()) throw InputError(impl_->catalog, place, "no such frame-view");
  const std::string where = fmt::format("{}: frame_views {}", impl_->catalog, place);
  FrameViewRecord record;
  record.sequence_id = sequence_id;
  record.frame = frame;
  record.camera = camera;
  record.image_ref = s.Text(0);
  record.mask_ref = s.Text(1);
  if (!s.IsNull(2) || !s.IsNull(3)) {
    record.registered.emplace();
    record.registered->joints = DecodeJoints(s.Blob(2), where);
    record.registered->camera_center = DecodeCenter(s.Blob(3), where);
  }
  if (impl_->num_facets > 0) record.visible_facets = DecodeVisibility(s.Blob(4), impl_->num_facets, where);
  s.Reset();
  return record;
}

FrameViewArrays Database::LoadAllFrameViews() const {
  std::lock_guard lock(impl_->mutex);
  if (!impl_->tracked)
    throw InputError(impl_->folder.string(), "",
                     "database is untracked: it has no poses for retrieval");
  FrameViewArrays arrays;
  arrays.num_facets = impl_->num_facets;
  arrays.words_per_view = (impl_->num_facets + 63) / 64;
  const int64_t count = CountRows(*impl_->sql, "frame_views");
  arrays.sequence_ids.reserve(count);
  arrays.frames.reserve(count);
  arrays.cameras.reserve(count);
  arrays.joints.reserve(count * kNumCanonicalJoints * 3);
  arrays.camera_centers.reserve(count * 3);
  arrays.visibility.reserve(count * arrays.words_per_view);

  SqliteStatement& s = impl_->sql->Prepare(
      "SELECT sequence_id, frame_index, camera_index, registered_joints, "
      "registered_camera_center, visibility FROM frame_views "
      "ORDER BY sequence_id, frame_index, camera_index");
  const size_t visibility_bytes = VisibilityBlobBytes(impl_->num_facets);
  while (s.Step()) {
    const int seq = static_cast<int>(s.Int(0)), frame = static_cast<int>(s.Int(1)),
              cam = static_cast<int>(s.Int(2));
    const std::string where =
        fmt::format("{}: frame_views {}", impl_->catalog, RowPlace(seq, frame, cam));
    const std::string joints = s.Blob(3), center = s.Blob(4);
    CheckBlobSize(joints, kJointsBlobBytes, where, "registered joints");
    CheckBlobSize(center, kCenterBlobBytes, where, "registered camera centre");
    arrays.sequence_ids.push_back(seq);
    arrays.frames.push_back(frame);
    arrays.cameras.push_back(cam);
    const size_t j0 = arrays.joints.size(), c0 = arrays.camera_centers.size();
    arrays.joints.resize(j0 + kNumCanonicalJoints * 3);
    std::memcpy(arrays.joints.data() + j0, joints.data(), kJointsBlobBytes);
    arrays.camera_centers.resize(c0 + 3);
    std::memcpy(arrays.camera_centers.data() + c0, center.data(), kCenterBlobBytes);
    if (impl_->num_facets > 0) {
      const std::string visibility = s.Blob(5);
      CheckBlobSize(visibility, visibility_bytes, where, "visibility");
      const size_t v0 = arrays.visibility.size();
      arrays.visibility.resize(v0 + arrays.words_per_view);
      std::memcpy(arrays.visibility.data() + v0, visibility.data(), visibility_bytes);
    }
  }
  return arrays;
}

cv::Mat Database::ReadImage(int sequence_id, int frame, int camera) const {
  std::string ref;
  {
    std::lock_guard lock(impl_->mutex);
    ref = impl_->Refs(sequence_id, frame, camera).first;
  }
  const Camera& cam = impl_->cameras.at(camera);
  return impl_->store->ReadImage(ref, frame, cam.width, cam.height);
}

cv::Mat Database::ReadMask(int sequence_id, int frame, int camera) const {
  std::string ref;
  {
    std::lock_guard lock(impl_->mutex);
    ref = impl_->Refs(sequence_id, frame, camera).second;
  }
  const Camera& cam = impl_->cameras.at(camera);
  return impl_->store->ReadMask(ref, cam.width, cam.height);
}

}  // namespace vbc
