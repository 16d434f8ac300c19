// Database: tracked poses written by `vbc track` (catalog.h, "Tracking").
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "vbc/database/catalog.h"
#include "vbc/database/catalog_impl.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

constexpr const char* kTrackingSchema = R"sql(
CREATE TABLE IF NOT EXISTS tracking_sequences (
  sequence_id INTEGER PRIMARY KEY,
  summary TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS tracking_frames (
  sequence_id INTEGER NOT NULL,
  frame_index INTEGER NOT NULL,
  residual REAL NOT NULL,
  confidence REAL NOT NULL,
  status TEXT NOT NULL,
  PRIMARY KEY (sequence_id, frame_index)) WITHOUT ROWID;
)sql";

void PutMeta(SqliteConnection& sql, const std::string& key, const Json& value) {
  sql.Prepare("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)").Bind(1, key).Bind(2, value.dump()).Run();
}

int64_t Count(SqliteConnection& sql, const std::string& query) {
  SqliteStatement& s = sql.Prepare(query);
  s.Step();
  const int64_t n = s.Int(0);
  s.Reset();
  return n;
}

}  // namespace

void Database::WriteTrackedSequence(int sequence_id, const std::vector<TrackedFrameInput>& frames,
                                    const TrackingActor& actor, const Json& summary) {
  std::lock_guard lock(impl_->mutex);
  Impl& impl = *impl_;
  impl.RequireWritable();
  const SequenceInfo info = impl.GetSequence(sequence_id);
  const std::string where = fmt::format("sequence '{}'", info.name);
  auto bad = [&](const std::string& problem) { throw InputError(impl.folder.string(), where, problem); };
  SqliteConnection& sql = *impl.sql;
  sql.Exec(kTrackingSchema);

  // Validate everything first.
  if (static_cast<int>(frames.size()) != info.num_frames)
    bad(fmt::format("{} tracked frames given, the sequence has {}", frames.size(), info.num_frames));
  if (FrameCount(sequence_id) != info.num_frames)
    bad(fmt::format("only {} of {} frames are stored; finish the capture or import first", FrameCount(sequence_id), info.num_frames));
  if (actor.joint_names.empty()) bad("the tracking actor has no joints");
  for (size_t i = 0; i < frames.size(); ++i) {
    const TrackedFrameInput& f = frames[i];
    const std::string at = fmt::format("frame {}: ", f.frame);
    if (f.frame != static_cast<int>(i)) bad(at + fmt::format("frames must be given in order 0..{}", info.num_frames - 1));
    if (f.pose.pose.rotations.size() != actor.joint_names.size())
      bad(at + fmt::format("pose has {} rotations, the actor {} joints", f.pose.pose.rotations.size(), actor.joint_names.size()));
    if (!AllFinite(f.pose.joints_in_world) || !f.pose.pose.root_translation.allFinite()) bad(at + "pose is not finite");
    if (static_cast<int>(f.registered.size()) != NumCameras() || static_cast<int>(f.visible_facets.size()) != NumCameras())
      bad(at + fmt::format("retrieval data for {} cameras, the database has {}", f.registered.size(), NumCameras()));
    for (int c = 0; c < NumCameras(); ++c) {
      if (!AllFinite(f.registered[c].joints) || !f.registered[c].camera_center.allFinite())
        bad(at + "registered values are not finite");
      if (f.visible_facets[c].num_facets != actor.num_facets)
        bad(at + fmt::format("visibility has {} facets, the actor {}", f.visible_facets[c].num_facets, actor.num_facets));
    }
    if (!std::isfinite(f.residual) || !(f.confidence >= 0 && f.confidence <= 1))
      bad(at + fmt::format("residual {} / confidence {} out of range", f.residual, f.confidence));
  }
  const bool same_actor = actor.joint_names == impl.joint_names && actor.num_facets == impl.num_facets;
  if (!same_actor) {
    // Another skeleton: only when no other sequence holds tracked poses.
    const int64_t others = Count(sql, fmt::format(
        "SELECT COUNT(*) FROM frames WHERE joints IS NOT NULL AND sequence_id != {}", sequence_id));
    if (others > 0)
      bad(fmt::format("other sequences are tracked with another actor ({} joints, {} facets; this one "
                      "has {} joints, {} facets): track them all again with the same actor (--replace)",
                      impl.joint_names.size(), impl.num_facets, actor.joint_names.size(), actor.num_facets));
  }

  SqliteTransaction transaction(&sql);
  if (!same_actor) {
    PutMeta(sql, "skeleton_joint_names", actor.joint_names);
    PutMeta(sql, "num_facets", actor.num_facets);
    PutMeta(sql, "actor", actor.name);
  }
  for (const TrackedFrameInput& f : frames) {
    sql.Prepare("UPDATE frames SET joints = ?, pose = ? WHERE sequence_id = ? AND frame_index = ?")
        .BindBlob(1, EncodeJoints(f.pose.joints_in_world))
        .BindBlob(2, EncodePose(f.pose.pose))
        .Bind(3, sequence_id)
        .Bind(4, f.frame)
        .Run();
    for (int c = 0; c < NumCameras(); ++c) {
      sql.Prepare("UPDATE frame_views SET registered_joints = ?, registered_camera_center = ?, visibility = ? "
                  "WHERE sequence_id = ? AND frame_index = ? AND camera_index = ?")
          .BindBlob(1, EncodeJoints(f.registered[c].joints))
          .BindBlob(2, EncodeCenter(f.registered[c].camera_center))
          .BindBlob(3, EncodeVisibility(f.visible_facets[c]))
          .Bind(4, sequence_id)
          .Bind(5, f.frame)
          .Bind(6, c)
          .Run();
    }
    sql.Prepare("INSERT OR REPLACE INTO tracking_frames (sequence_id, frame_index, residual, confidence, status) "
                "VALUES (?, ?, ?, ?, ?)")
        .Bind(1, sequence_id)
        .Bind(2, f.frame)
        .Bind(3, f.residual)
        .Bind(4, f.confidence)
        .Bind(5, f.status)
        .Run();
  }
  sql.Prepare("INSERT OR REPLACE INTO tracking_sequences (sequence_id, summary) VALUES (?, ?)")
      .Bind(1, sequence_id)
      .Bind(2, summary.dump())
      .Run();
  // Tracked once every frame of every sequence has a pose.
  const bool all = impl.AllFramesTracked();
  PutMeta(sql, "tracked", all);
  transaction.Commit();
  impl.tracked = all;
  if (!same_actor) {
    impl.joint_names = actor.joint_names;
    impl.num_facets = actor.num_facets;
    impl.actor_name = actor.name;
  }
}

std::vector<std::pair<int, Json>> Database::TrackedSequences() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<std::pair<int, Json>> out;
  if (!impl_->sql->TableExists("tracking_sequences")) return out;
  SqliteStatement& s = impl_->sql->Prepare("SELECT sequence_id, summary FROM tracking_sequences ORDER BY sequence_id");
  while (s.Step()) {
    out.emplace_back(static_cast<int>(s.Int(0)), ParseMeta(s.Text(1), "tracking_sequences.summary", impl_->catalog));
  }
  return out;
}

std::vector<FrameTrackingRecord> Database::LoadFrameTracking(int sequence_id) const {
  std::lock_guard lock(impl_->mutex);
  std::vector<FrameTrackingRecord> out;
  if (!impl_->sql->TableExists("tracking_frames")) return out;
  SqliteStatement& s = impl_->sql->Prepare(
      "SELECT frame_index, residual, confidence, status FROM tracking_frames WHERE sequence_id = ? ORDER BY frame_index");
  s.Bind(1, sequence_id);
  while (s.Step()) out.push_back({static_cast<int>(s.Int(0)), s.Double(1), s.Double(2), s.Text(3)});
  return out;
}

void Database::ClearTrackedPoses(const std::vector<int>& sequence_ids) {
  std::lock_guard lock(impl_->mutex);
  Impl& impl = *impl_;
  impl.RequireWritable();
  SqliteConnection& sql = *impl.sql;
  sql.Exec(kTrackingSchema);
  // The rows of the chosen sequences (ids are integers: formatted into the statement).
  const std::string where = sequence_ids.empty() ? "" : fmt::format(" WHERE sequence_id IN ({})", fmt::join(sequence_ids, ", "));
  SqliteTransaction transaction(&sql);
  sql.Exec("UPDATE frames SET joints = NULL, pose = NULL" + where);
  sql.Exec("UPDATE frame_views SET registered_joints = NULL, registered_camera_center = NULL, visibility = NULL" + where);
  sql.Exec("DELETE FROM tracking_frames" + where);
  sql.Exec("DELETE FROM tracking_sequences" + where);
  PutMeta(sql, "tracked", false);
  transaction.Commit();
  impl.tracked = false;
}

std::optional<JointArrayF> Database::LoadFrameJoints(int sequence_id, int frame, PoseKind kind) const {
  std::lock_guard lock(impl_->mutex);
  const std::string place = RowPlace(sequence_id, frame);
  if (!HasFrame(sequence_id, frame)) throw InputError(impl_->catalog, place, "no such frame");
  const char* table = kind == PoseKind::kTracked ? "frames" : "true_poses";
  SqliteStatement& s = impl_->sql->Prepare(fmt::format(
      "SELECT joints FROM {} WHERE sequence_id = ? AND frame_index = ?", table));
  s.Bind(1, sequence_id).Bind(2, frame);
  std::optional<JointArrayF> joints;
  if (s.Step() && !s.IsNull(0)) joints = DecodeJoints(s.Blob(0), fmt::format("{}: {} {}", impl_->catalog, table, place));
  s.Reset();
  return joints;
}

}  // namespace vbc
