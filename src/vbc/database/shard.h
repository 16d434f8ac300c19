// Shards of a database run (DESIGN.md §9, issue 27): `vbc studio capture` and `vbc track` with
// `--shard I/N` do the sequences whose index in the run's sequence list is
// I modulo N, and write them into a staging area of their own, DB/shards/<kind>-I-of-N/ (a small
// vbc database: its own catalog.sqlite and files, plus shard.json), never into DB's catalog: SQLite
// cannot take many writers on a shared filesystem. `vbc db merge` (shard_merge.h) folds the staging
// areas into the catalog in one transaction.
//
// shard.json (written atomically when the shard starts, again with "complete": true when it ends):
//   {"format": "vbc shard", "version": 1, "kind": "capture", "index": 0, "count": 4,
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
// (`vbc db segment` is not sharded: its median plates and its main-light estimate are over all
// the sequences it segments.)
enum class ShardKind { kCapture, kTrack };
const char* ShardKindName(ShardKind kind);  // "capture", "track"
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

// The sequences of `all` this shard does (every name when not sharded).
std::vector<std::string> OwnedSequences(const std::vector<std::string>& all, const ShardSpec& spec);

// SHA-256 of the cameras' JSON (CameraToJson, in order).
std::string CalibrationDigest(const std::vector<Camera>& cameras);

// What a shard read of DB's catalog, as a SHA-256: its cameras, actor digest,
// tracked state, provenance, sequences (names, frame counts, completeness) and which of them are
// tracked and segmented. A merge refuses shards whose database digest is not the catalog's now:
// shards of another database, or of this one before another merge changed it.
std::string DatabaseFingerprint(const Database& db);

// The staging area of a track shard: a copy of DB's catalog in `shard_folder`, and a
// relative symbolic link there to every other entry of DB's folder (images, videos, masks,
// plates, actor.glb, ...; not shards/), so that the staging folder opens as the database itself
// and what the shard writes (rows, files replaced atomically) stays in it. An existing staging
// catalog is kept (a rerun resumes). InputError naming DB when its catalog has a hot journal (a
// writer was interrupted: open DB once to recover it).
void StageDatabaseCopy(const std::filesystem::path& database_folder, const std::filesystem::path& shard_folder);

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
