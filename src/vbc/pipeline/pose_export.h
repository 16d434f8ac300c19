// `vbc db poses`: a database's stored poses (tracked or true) as JSON or BVH.
//
// JSON (FILE.json), world metres (vbc's world: +Y up):
//   {"database": "<folder>", "which": "tracked" | "true",
//    "canonical_joint_names": ["pelvis", ... 16 names in CanonicalJoint order],
//    "sequences": [{"name": "walk_dir000", "fps": 30,
//                   "frames": [{"frame": 0, "canonical_joints": [[x, y, z] x 16]}, ...]}, ...]}
// Every sequence (or the one asked for), every stored frame in ascending order.
// BVH (FILE.bvh): one sequence (required when the database has several), on the skeleton of the
// database's actor (DB/actor.glb, or PoseExportOptions::actor), the stored full poses
// (FramePose::pose) at the sequence's fps, metres; end sites as motion/bvh_export.h writes them.
// Its frames must be 0..n-1 without gaps.
// Errors (InputError): a frame without a pose of that kind (naming sequence and frame) in a
// sequence that has others; "database has no tracked poses" / "no true poses" when the sequence
// has none; an unknown sequence (listing the names); a stored pose whose joint count is not the
// actor skeleton's; an unknown output extension (expected .json or .bvh).
// Outputs are written atomically.
#pragma once

#include <filesystem>
#include <string>

#include "vbc/body/skeleton.h"
#include "vbc/database/catalog.h"
#include "vbc/motion/motion.h"
#include "vbc/util/json_io.h"

namespace vbc {

const char* PoseKindName(PoseKind kind);  // "tracked", "true"
// Throws InputError listing the accepted names.
PoseKind PoseKindFromName(const std::string& name);

struct PoseExportOptions {
  // Which poses: the tracked ones (what retrieval uses) or the true ones (virtual studio only).
  PoseKind which = PoseKind::kTracked;
  // Sequence name; "" = all (JSON) or the only one (BVH).
  std::string sequence;
  // Actor whose skeleton the BVH uses; "" = DB/actor.glb. Not used for JSON.
  std::filesystem::path actor;
  // Throws InputError naming the field, the value and the rule (nothing to check yet).
  void Check() const {}
};

struct PoseExportSummary {
  std::string format;  // "json" or "bvh"
  int sequences = 0;
  int frames = 0;
  std::string ToText() const;
};

// The poses JSON of the database (see above).
Json DatabasePosesJson(const Database& db, PoseKind which, const std::string& sequence);

// Reads the poses JSON back (a tracking input, `vbc track --markers FILE.json`): the canonical
// joints of sequence `sequence` (or of the file's only sequence when it holds one), indexed by
// frame, NaN for frames the file does not hold. InputError naming the file for a malformed file,
// a wrong joint count, or an unknown sequence (listing the file's).
std::vector<std::array<Vec3d, kNumCanonicalJoints>> ReadPosesJson(const std::filesystem::path& file,
                                                                  const std::string& sequence);

// One sequence's stored full poses as a motion on `skeleton` (metres, the sequence's fps).
Motion SequencePosesMotion(const Database& db, PoseKind which, int sequence_id, const Skeleton& skeleton);

// Opens the database at `database_folder` and writes `output` (.json or .bvh).
PoseExportSummary ExportDatabasePoses(const PoseExportOptions& options, const std::filesystem::path& database_folder,
                                      const std::filesystem::path& output);

}  // namespace vbc
