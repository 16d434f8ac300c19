#include "vbc/pipeline/pose_export.h"

#include <limits>

#include <fmt/format.h>

#include "vbc/actor/actor_gltf.h"
#include "vbc/body/body_parts.h"
#include "vbc/motion/bvh_export.h"
#include "vbc/util/exception.h"
#include "vbc/util/strings.h"

namespace vbc {

namespace fs = std::filesystem;

const char* PoseKindName(PoseKind kind) { return kind == PoseKind::kTracked ? "tracked" : "true"; }

PoseKind PoseKindFromName(const std::string& name) {
  if (name == "tracked") return PoseKind::kTracked;
  if (name == "true") return PoseKind::kTrue;
  throw InputError("--which '" + name + "': expected tracked or true");
}

std::string PoseExportSummary::ToText() const {
  return fmt::format("{} sequence(s), {} frame(s) as {}", sequences, frames, format);
}

namespace {

std::vector<std::string> SequenceNames(const Database& db) {
  std::vector<std::string> names;
  for (const SequenceInfo& s : db.Sequences()) names.push_back(s.name);
  return names;
}

// The sequences to export: all, or the one named.
std::vector<SequenceInfo> SelectSequences(const Database& db, const std::string& sequence) {
  if (sequence.empty()) return db.Sequences();
  const std::optional<int> id = db.FindSequence(sequence);
  if (!id) {
    throw InputError(db.folder().string(), "sequence '" + sequence + "'",
                     "no such sequence (the database has: " + JoinNames(SequenceNames(db)) + ")");
  }
  return {db.Sequence(*id)};
}

// One sequence's stored frames, each loaded by `load` (a pose or its canonical joints), in
// ascending frame order. InputError when the sequence has none of that kind at all, or a frame
// lacks one while others have it.
template <typename Loaded, typename Load>
std::vector<std::pair<int, Loaded>> LoadSequenceFrames(const Database& db, PoseKind which, const SequenceInfo& seq,
                                                       const Load& load) {
  const std::vector<int> frames = db.CompletedFrames(seq.id);
  std::vector<std::pair<int, Loaded>> loaded;
  int missing = -1;
  for (int f : frames) {
    std::optional<Loaded> one = load(f);
    if (one) {
      loaded.emplace_back(f, std::move(*one));
    } else if (missing < 0) {
      missing = f;
    }
  }
  if (loaded.empty()) {
    throw InputError(db.folder().string(), "sequence '" + seq.name + "'",
                     which == PoseKind::kTracked ? "database has no tracked poses (an untracked import?)"
                                                 : "database has no true poses (only the virtual studio stores them)");
  }
  if (missing >= 0) {
    throw InputError(db.folder().string(), fmt::format("sequence '{}', frame {}", seq.name, missing),
                     fmt::format("no {} pose stored (other frames of the sequence have one)", PoseKindName(which)));
  }
  return loaded;
}

std::vector<std::pair<int, FramePose>> LoadSequencePoses(const Database& db, PoseKind which, const SequenceInfo& seq) {
  return LoadSequenceFrames<FramePose>(db, which, seq, [&](int f) { return db.LoadFramePose(seq.id, f, which); });
}

// Only the canonical joints: true poses of a database tracked with another actor than it was
// filmed with are of that actor's skeleton, which the catalog's joint names no longer describe,
// but their joints are still world positions.
std::vector<std::pair<int, JointArrayF>> LoadSequenceJoints(const Database& db, PoseKind which, const SequenceInfo& seq) {
  return LoadSequenceFrames<JointArrayF>(db, which, seq, [&](int f) { return db.LoadFrameJoints(seq.id, f, which); });
}

}  // namespace

Json DatabasePosesJson(const Database& db, PoseKind which, const std::string& sequence) {
  Json j;
  j["database"] = db.folder().string();
  j["which"] = PoseKindName(which);
  Json names = Json::array();
  for (int c = 0; c < kNumCanonicalJoints; ++c) names.push_back(CanonicalJointName(static_cast<CanonicalJoint>(c)));
  j["canonical_joint_names"] = names;
  j["sequences"] = Json::array();
  const std::vector<SequenceInfo> sequences = SelectSequences(db, sequence);
  if (sequences.empty()) throw InputError(db.folder().string(), "", "database has no sequences");
  for (const SequenceInfo& seq : sequences) {
    Json s;
    s["name"] = seq.name;
    s["fps"] = seq.fps;
    s["frames"] = Json::array();
    for (const auto& [frame, joints_in_world] : LoadSequenceJoints(db, which, seq)) {
      Json joints = Json::array();
      for (const Vec3f& p : joints_in_world) joints.push_back({p.x(), p.y(), p.z()});
      s["frames"].push_back({{"frame", frame}, {"canonical_joints", joints}});
    }
    j["sequences"].push_back(std::move(s));
  }
  return j;
}

std::vector<std::array<Vec3d, kNumCanonicalJoints>> ReadPosesJson(const fs::path& file, const std::string& sequence) {
  const Json json = ReadJsonFile(file);
  const std::string source = file.string();
  if (!json.is_object() || !json.contains("sequences") || !json["sequences"].is_array())
    throw InputError(source, "", "not a vbc poses file (expected \"sequences\": [...], as vbc db poses writes)");
  const Json* chosen = nullptr;
  std::vector<std::string> names;
  for (const Json& s : json["sequences"]) {
    names.push_back(GetJsonFieldOr<std::string>(s, "name", "", source));
    if (names.back() == sequence) chosen = &s;
  }
  if (chosen == nullptr && json["sequences"].size() == 1) chosen = &json["sequences"][0];
  if (chosen == nullptr)
    throw InputError(source, "", fmt::format("no sequence '{}' (the file has: {})", sequence, fmt::join(names, ", ")));
  std::vector<std::array<Vec3d, kNumCanonicalJoints>> rows;
  std::array<Vec3d, kNumCanonicalJoints> missing;
  missing.fill(Vec3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  for (const Json& frame : chosen->value("frames", Json::array())) {
    const int f = frame.value("frame", -1);
    const Json joints = frame.value("canonical_joints", Json());
    if (f < 0 || f > 10000000 || !joints.is_array() || joints.size() != kNumCanonicalJoints)
      throw InputError(source, fmt::format("frame {}", f), fmt::format("expected a frame number and {} canonical joints", kNumCanonicalJoints));
    if (static_cast<int>(rows.size()) <= f) rows.resize(f + 1, missing);
    for (int j = 0; j < kNumCanonicalJoints; ++j) {
      const Json& p = joints[j];
      if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
        throw InputError(source, fmt::format("frame {} joint {}", f, j), "expected [x, y, z]");
      rows[f][j] = Vec3d(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    }
  }
  return rows;
}

Motion SequencePosesMotion(const Database& db, PoseKind which, int sequence_id, const Skeleton& skeleton) {
  const SequenceInfo seq = db.Sequence(sequence_id);
  Motion motion;
  motion.source = (db.folder() / seq.name).string();
  motion.format = "";
  motion.skeleton = skeleton;
  motion.fps = seq.fps;
  motion.unit_hint_m = 1.0;
  for (auto& [frame, pose] : LoadSequencePoses(db, which, seq)) {
    if (frame != motion.num_frames()) {
      throw InputError(db.folder().string(), fmt::format("sequence '{}', frame {}", seq.name, motion.num_frames()),
                       "frame not stored: a BVH needs frames 0..n-1 without gaps");
    }
    if (static_cast<int>(pose.pose.rotations.size()) != skeleton.num_joints()) {
      throw InputError(db.folder().string(), fmt::format("sequence '{}', frame {}", seq.name, frame),
                       fmt::format("the stored pose has {} joint rotations but the actor's skeleton has {} joints",
                                   pose.pose.rotations.size(), skeleton.num_joints()));
    }
    motion.frames.push_back(std::move(pose.pose));
  }
  return motion;
}

PoseExportSummary ExportDatabasePoses(const PoseExportOptions& options, const fs::path& database_folder,
                                      const fs::path& output) {
  options.Check();
  const std::string extension = ToLower(output.extension().string());
  if (extension != ".json" && extension != ".bvh") {
    throw InputError(output.string(), "", "unknown extension '" + output.extension().string() + "': expected .json or .bvh");
  }
  const Database db = Database::Open(database_folder, /*read_only=*/true);
  PoseExportSummary summary;
  if (extension == ".json") {
    const Json j = DatabasePosesJson(db, options.which, options.sequence);
    summary.format = "json";
    for (const Json& s : j["sequences"]) {
      ++summary.sequences;
      summary.frames += static_cast<int>(s["frames"].size());
    }
    WriteJsonFile(output, j);
    return summary;
  }

  // BVH: one sequence on the actor's skeleton.
  std::string sequence = options.sequence;
  if (sequence.empty()) {
    const std::vector<std::string> names = SequenceNames(db);
    if (names.size() != 1) {
      throw InputError(output.string(), "",
                       fmt::format("a BVH holds one sequence: pass --sequence (the database has {}: {})", names.size(),
                                   JoinNames(names)));
    }
    sequence = names[0];
  }
  const SequenceInfo seq = SelectSequences(db, sequence)[0];
  if (options.which == PoseKind::kTrue && fs::exists(database_folder / kDatabaseCapturedActorFileName)) {
    throw InputError(database_folder.string(), "--which true",
                     fmt::format("the database is tracked with another actor than it was filmed with ({}); a BVH of its "
                                 "true poses would need that actor's skeleton (the JSON output has their joints)",
                                 kDatabaseCapturedActorFileName));
  }
  const fs::path actor_file = options.actor.empty() ? database_folder / kDatabaseActorFileName : options.actor;
  if (!fs::exists(actor_file)) {
    throw InputError(actor_file.string(), "", "actor file absent (a BVH needs the skeleton the database was captured with; pass --actor)");
  }
  const Actor actor = LoadActor(actor_file);
  if (!db.skeleton_joint_names().empty() && db.skeleton_joint_names() != actor.skeleton.joint_names) {
    throw InputError(actor_file.string(), "",
                     fmt::format("skeleton of {} joints differs from the database's {} joint names", actor.skeleton.num_joints(),
                                 db.skeleton_joint_names().size()));
  }
  const Motion motion = SequencePosesMotion(db, options.which, seq.id, actor.skeleton);
  WriteBvh(output, motion);
  summary.format = "bvh";
  summary.sequences = 1;
  summary.frames = motion.num_frames();
  return summary;
}

}  // namespace vbc
