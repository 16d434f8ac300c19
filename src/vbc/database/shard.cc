#include "vbc/database/shard.h"

#include <fmt/format.h>

#include <sstream>

#include "vbc/camera/calibration_io.h"
#include "vbc/database/catalog.h"
#include "vbc/database/sqlite.h"
#include "vbc/util/exception.h"
#include "vbc/util/sha256.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {
constexpr const char* kManifestFormat = "vbc shard";
constexpr int kManifestVersion = 1;
constexpr int kMaxShards = 10000;
}  // namespace

std::string ShardSpec::ToString() const { return fmt::format("{}/{}", index, count); }

ShardSpec ParseShardSpec(const std::string& text, const std::string& flag) {
  std::istringstream stream(text);
  int index = -1, count = 0;
  char slash = 0;
  if (!(stream >> index >> slash >> count) || slash != '/' || !stream.eof() || count < 1 || count > kMaxShards ||
      index < 0 || index >= count)
    throw InputError(fmt::format("{} '{}': expected I/N with 0 <= I < N <= {} (0-based, e.g. 0/4 ... 3/4)", flag, text,
                                 kMaxShards));
  return ShardSpec{index, count};
}

const char* ShardKindName(ShardKind kind) {
  switch (kind) {
    case ShardKind::kCapture: return "capture";
    case ShardKind::kTrack: return "track";
    case ShardKind::kSegment: return "segment";
  }
  return "?";
}

ShardKind ShardKindFromName(const std::string& name) {
  for (ShardKind k : {ShardKind::kCapture, ShardKind::kTrack, ShardKind::kSegment})
    if (name == ShardKindName(k)) return k;
  throw InputError(fmt::format("shard kind '{}': expected capture, track or segment", name));
}

fs::path ShardFolder(const fs::path& database_folder, ShardKind kind, const ShardSpec& spec) {
  return database_folder / kShardsFolderName / fmt::format("{}-{}-of-{}", ShardKindName(kind), spec.index, spec.count);
}

std::string ShardManifest::SettingsDigest() const { return Sha256Hex(settings.dump()); }

Json ShardManifest::ToJson() const {
  return {{"format", kManifestFormat},   {"version", kManifestVersion},  {"kind", ShardKindName(kind)},
          {"index", spec.index},         {"count", spec.count},          {"database", database},
          {"calibration", calibration},  {"actor", actor},               {"settings", settings},
          {"settings_digest", SettingsDigest()}, {"sequences", sequences}, {"owned", owned},
          {"complete", complete}};
}

ShardManifest ShardManifest::FromJson(const Json& json, const std::string& source) {
  if (!json.is_object() || json.value("format", Json()) != kManifestFormat)
    throw InputError(source, "", "not a vbc shard manifest");
  const int64_t version = GetJsonInt(json, "version", source, 1, 1 << 20);
  if (version > kManifestVersion)
    throw InputError(source, "version", fmt::format("{} is newer than this vbc reads ({})", version, kManifestVersion));
  ShardManifest m;
  m.kind = ShardKindFromName(GetJsonField<std::string>(json, "kind", source));
  m.spec.count = static_cast<int>(GetJsonInt(json, "count", source, 1, kMaxShards));
  m.spec.index = static_cast<int>(GetJsonInt(json, "index", source, 0, m.spec.count - 1));
  m.database = GetJsonField<std::string>(json, "database", source);
  m.calibration = GetJsonField<std::string>(json, "calibration", source);
  m.actor = GetJsonField<std::string>(json, "actor", source);
  m.settings = GetJsonField<Json>(json, "settings", source);
  m.sequences = GetJsonField<std::vector<std::string>>(json, "sequences", source);
  m.owned = GetJsonField<std::vector<std::string>>(json, "owned", source);
  m.complete = GetJsonField<bool>(json, "complete", source);
  return m;
}

std::vector<std::string> OwnedSequences(const std::vector<std::string>& all, const ShardSpec& spec) {
  std::vector<std::string> owned;
  for (size_t i = 0; i < all.size(); ++i)
    if (spec.Owns(static_cast<int>(i))) owned.push_back(all[i]);
  return owned;
}

fs::path NonDefaultActor(const fs::path& actor_file, const fs::path& database_folder) {
  std::error_code ec;
  if (!actor_file.empty() && fs::weakly_canonical(actor_file, ec) == fs::weakly_canonical(database_folder / kDatabaseActorFileName, ec))
    return {};
  return actor_file;
}

ShardManifest DatabaseShardManifest(ShardKind kind, const ShardSpec& spec, const fs::path& database_folder,
                                    const std::vector<std::string>& sequences, const fs::path& actor_file, Json settings) {
  ShardManifest manifest;
  manifest.kind = kind;
  manifest.spec = spec;
  {
    const Database db = Database::Open(database_folder, /*read_only=*/true);
    manifest.database = DatabaseFingerprint(db);
    manifest.calibration = CalibrationDigest(db.Cameras());
    manifest.sequences = sequences;
    if (manifest.sequences.empty())
      for (const SequenceInfo& s : db.Sequences()) manifest.sequences.push_back(s.name);
  }
  const fs::path actor = actor_file.empty() ? database_folder / kDatabaseActorFileName : actor_file;
  manifest.actor = fs::exists(actor) ? FileSha256Hex(actor) : "";
  manifest.settings = std::move(settings);
  manifest.owned = OwnedSequences(manifest.sequences, spec);
  return manifest;
}

std::string CalibrationDigest(const std::vector<Camera>& cameras) {
  Json json = Json::array();
  for (const Camera& c : cameras) json.push_back(CameraToJson(c));
  return Sha256Hex(json.dump());
}

std::string DatabaseFingerprint(const Database& db) {
  Json sequences = Json::array();
  for (const SequenceInfo& s : db.Sequences()) sequences.push_back({s.name, s.num_frames, s.complete});
  Json tracked = Json::array(), segmented = Json::array();
  for (const auto& [id, summary] : db.TrackedSequences()) tracked.push_back(id);
  for (const auto& [id, summary] : db.Segmentations()) segmented.push_back(id);
  const Json j = {{"cameras", CalibrationDigest(db.Cameras())}, {"actor", db.actor_digest()},
                  {"tracked", db.tracked()}, {"provenance", db.provenance()}, {"sequences", sequences},
                  {"tracked_sequences", tracked}, {"segmented_sequences", segmented}};
  return Sha256Hex(j.dump());
}

namespace {

// True when `prefix` is `path` or one of its parent folders (component by component).
bool IsWithin(const fs::path& path, const fs::path& prefix) {
  auto p = path.begin();
  for (auto q = prefix.begin(); q != prefix.end(); ++q, ++p)
    if (p == path.end() || *p != *q) return false;
  return true;
}

// Stages DB/`relative` in the shard folder: a relative link to it, or, when it is a folder the
// shard writes into (or holds one), a real folder whose entries are staged in turn.
void StageEntry(const fs::path& database_folder, const fs::path& shard_folder, const fs::path& relative,
                const std::vector<fs::path>& written_folders) {
  const fs::path target = database_folder / relative, staged = shard_folder / relative;
  bool mirror = false;
  for (const fs::path& w : written_folders) mirror = mirror || IsWithin(w, relative) || IsWithin(relative, w);
  if (mirror && fs::is_directory(target)) {
    fs::create_directories(staged);
    for (const auto& entry : fs::directory_iterator(target))
      if (!entry.path().filename().string().starts_with("."))
        StageEntry(database_folder, shard_folder, relative / entry.path().filename(), written_folders);
    return;
  }
  if (fs::exists(fs::symlink_status(staged))) return;  // linked before, or written by the shard
  fs::path back = fs::path("..") / "..";  // from DB/shards/<name>/ to DB/
  for (auto it = relative.begin(); std::next(it) != relative.end(); ++it) back /= "..";
  fs::create_symlink(back / relative, staged);
}

// Removes the segmentation records of `names` from the catalog `catalog`.
void ForgetSegmentations(const fs::path& catalog, const std::vector<std::string>& names) {
  SqliteConnection sql(catalog.string(), /*read_only=*/false);
  if (!sql.TableExists("segmentation_sequences")) return;
  for (const std::string& name : names)
    sql.Prepare("DELETE FROM segmentation_sequences WHERE sequence_id IN (SELECT sequence_id FROM sequences WHERE name = ?)")
        .Bind(1, name)
        .Run();
}

}  // namespace

void StageDatabaseCopy(const fs::path& database_folder, const fs::path& shard_folder, const StageOptions& options) {
  const fs::path catalog = database_folder / kCatalogFileName;
  if (!fs::exists(catalog)) throw InputError(database_folder.string(), "", "not a vbc database: no catalog.sqlite");
  if (fs::exists(catalog.string() + "-journal"))
    throw InputError(database_folder.string(), "", "its catalog has the journal of an interrupted write: run vbc db info on it once, then the shard");
  fs::create_directories(shard_folder);
  if (!fs::exists(shard_folder / kCatalogFileName)) {
    const fs::path tmp = shard_folder / ".catalog.sqlite.tmp-stage";
    fs::copy_file(catalog, tmp, fs::copy_options::overwrite_existing);
    if (!options.unsegmented.empty()) ForgetSegmentations(tmp, options.unsegmented);
    fs::rename(tmp, shard_folder / kCatalogFileName);
  }
  for (const auto& entry : fs::directory_iterator(database_folder)) {
    const std::string name = entry.path().filename().string();
    if (name == kShardsFolderName || name.starts_with(kCatalogFileName) || name.starts_with(".")) continue;
    StageEntry(database_folder, shard_folder, name, options.written_folders);
  }
}

ShardManifest ReadShardManifest(const fs::path& shard_folder) {
  const fs::path file = shard_folder / kShardManifestFileName;
  if (!fs::exists(file)) throw InputError(shard_folder.string(), "", "not a shard: no shard.json");
  return ShardManifest::FromJson(ReadJsonFile(file), file.string());
}

void WriteShardManifest(const fs::path& shard_folder, const ShardManifest& manifest) {
  WriteJsonFile(shard_folder / kShardManifestFileName, manifest.ToJson());
}

void BeginShard(const fs::path& shard_folder, ShardManifest manifest) {
  manifest.complete = false;
  if (fs::exists(shard_folder / kShardManifestFileName)) {
    const ShardManifest old = ReadShardManifest(shard_folder);
    const bool same = old.kind == manifest.kind && old.spec.index == manifest.spec.index &&
                      old.spec.count == manifest.spec.count && old.database == manifest.database &&
                      old.calibration == manifest.calibration && old.actor == manifest.actor &&
                      old.SettingsDigest() == manifest.SettingsDigest() && old.sequences == manifest.sequences;
    if (!same)
      throw InputError(shard_folder.string(), "",
                       "holds a shard of another run (other database, calibration, actor or settings): remove the "
                       "folder to start this shard over");
    if (old.complete) return;  // a rerun of a finished shard changes nothing
  }
  WriteShardManifest(shard_folder, manifest);
}

void FinishShard(const fs::path& shard_folder) {
  ShardManifest m = ReadShardManifest(shard_folder);
  m.complete = true;
  WriteShardManifest(shard_folder, m);
}

}  // namespace vbc
