// Shards of a database run (DESIGN.md §9, issue 27): `vbc studio capture`, `vbc track` and
// `vbc db segment` with `--shard I/N` do the sequences whose index in the run's sequence list is
// I modulo N, and write them into a staging area of their own, DB/shards/<kind>-I-of-N/ (a small
// vbc database: its own catalog.sqlite and files, plus shard.json), never into DB's catalog: SQLite
// cannot take many writers on a shared filesystem. `vbc db merge` (shard_merge.h) folds the staging
// areas into the catalog in one transaction.
//
// shard.json (written atomically when the shard starts, again with "complete": true when it ends):
//   {"format": "vbc shard", "version": 1, "kind": "capture" | "track" | "segment", "index": 0, "count": 4,
//    "database": <digest of what the run read of DB's catalog; "" for a capture into a new DB>,
//    "calibration": <SHA-256 of the cameras' JSON>, "actor": <SHA-256 of the actor .glb>,
//    "settings": {...the run's options...}, "settings_digest": <SHA-256 of settings>,
//    "sequences": [names of the run, in order], "owned": [names this shard does], "complete": bool}
// Indices are 0-based (Slurm's SLURM_ARRAY_TASK_ID with --array=0-(N-1)).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vbc/camera/camera.h"
#include "vbc/util/json_io.h"

namespace vbc {

class Database;

// One shard of N; count 0 = not sharded.
struct ShardSpec {
  int index = 0;  // 0..count-1
  int count = 0;  // >= 1 when sharded
  bool sharded() const { return count > 0; }
  // True when sequence number `i` (0-based, in the run's order) belongs to this shard.
  bool Owns(int i) const { return !sharded() || i % count == index; }
  std::string ToString() const;  // "I/N"
};

// "I/N" with 0 <= I < N <= 10000; InputError naming `flag` otherwise.
ShardSpec ParseShardSpec(const std::string& text, const std::string& flag = "--shard");

// What a shard ran.
enum class ShardKind { kCapture, kTrack, kSegment };
const char* ShardKindName(ShardKind kind);  // "capture", "track", "segment"
ShardKind ShardKindFromName(const std::string& name);  // InputError listing the names

inline constexpr const char* kShardsFolderName = "shards";
inline constexpr const char* kShardManifestFileName = "shard.json";

// DB/shards/<kind>-I-of-N.
std::filesystem::path ShardFolder(const std::filesystem::path& database_folder, ShardKind kind, const ShardSpec& spec);

struct ShardManifest {
  ShardKind kind = ShardKind::kCapture;
  ShardSpec spec;
  std::string database;     // digest of DB's catalog as the run read it ("" = a new database)
  std::string calibration;  // CalibrationDigest of the cameras
  std::string actor;        // SHA-256 of the actor .glb
  Json settings = Json::object();
  std::vector<std::string> sequences;  // the run's sequences, in order
  std::vector<std::string> owned;      // this shard's
  bool complete = false;

  std::string SettingsDigest() const;  // SHA-256 of settings.dump()
  Json ToJson() const;
  // InputError naming `source` and the field when `json` is not a shard manifest.
  static ShardManifest FromJson(const Json& json, const std::string& source);
};

// `actor_file`, or empty when it names DB's own actor.glb (a run's default actor).
std::filesystem::path NonDefaultActor(const std::filesystem::path& actor_file, const std::filesystem::path& database_folder);

// The manifest of shard `spec` of a run on the database in `database_folder` (track, segment):
// its fingerprint and calibration, the run's sequences (`sequences`, else all of DB's, in its
// order) and the shard's share, the SHA-256 of the run's actor (`actor_file`, else DB's
// actor.glb; "" when there is none) and `settings`.
ShardManifest DatabaseShardManifest(ShardKind kind, const ShardSpec& spec, const std::filesystem::path& database_folder,
                                    const std::vector<std::string>& sequences, const std::filesystem::path& actor_file,
                                    Json settings);

// The sequences of `all` this shard does (every name when not sharded).
std::vector<std::string> OwnedSequences(const std::vector<std::string>& all, const ShardSpec& spec);

// SHA-256 of the cameras' JSON (CameraToJson, in order).
std::string CalibrationDigest(const std::vector<Camera>& cameras);

// What a shard read of DB's catalog, as a SHA-256: its cameras, actor digest,
// tracked state, provenance, sequences (names, frame counts, completeness) and which of them are
// tracked and segmented. A merge refuses shards whose database digest is not the catalog's now:
// shards of another database, or of this one before another merge changed it.
std::string DatabaseFingerprint(const Database& db);

// What a shard writes besides catalog rows, for StageDatabaseCopy.
struct StageOptions {
  // Folders of DB (relative, e.g. "plates", "masks/walk_dir000") the shard replaces files in: staged
  // as real folders (down to every file) of links to DB's files, so that a file the shard writes
  // atomically replaces its link and stays in the staging area. Absent folders are skipped.
  std::vector<std::filesystem::path> written_folders;
  // Sequences whose segmentation records the catalog copy leaves out, so that a segment shard's
  // record of a sequence says that the shard segmented it (a rerun resumes after it).
  std::vector<std::string> unsegmented;
};

// The staging area of a track or segment shard: a copy of DB's catalog in `shard_folder`, and a
// relative symbolic link there to every other entry of DB's folder (images, videos, masks,
// plates, actor.glb, ...; not shards/), so that the staging folder opens as the database itself
// and what the shard writes (rows, files replaced atomically) stays in it. An existing staging
// catalog is kept and missing links are added (a rerun resumes). InputError naming DB when its
// catalog has a hot journal (a writer was interrupted: open DB once to recover it).
void StageDatabaseCopy(const std::filesystem::path& database_folder, const std::filesystem::path& shard_folder,
                       const StageOptions& options = {});

// Reads FOLDER/shard.json; InputError naming the file when absent or malformed.
ShardManifest ReadShardManifest(const std::filesystem::path& shard_folder);
// Writes FOLDER/shard.json atomically (creating FOLDER).
void WriteShardManifest(const std::filesystem::path& shard_folder, const ShardManifest& manifest);

// Starts or resumes a shard in `shard_folder`: writes `manifest` (not complete) unless the folder
// already holds the manifest of the same run (kind, spec, database, calibration, actor, settings),
// which a rerun resumes; InputError naming the folder when it holds another run's shard (remove it
// to start over).
void BeginShard(const std::filesystem::path& shard_folder, ShardManifest manifest);
// Marks the shard complete (rewrites shard.json).
void FinishShard(const std::filesystem::path& shard_folder);

}  // namespace vbc
