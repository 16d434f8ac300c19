#include "vbc/database/db_merge.h"

#include <fmt/format.h>

#include <regex>

#include "vbc/database/catalog.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

std::string ShardRun::Name() const { return fmt::format("{} of {}", ShardKindName(kind), count); }

std::vector<ShardRun> FindShardRuns(const fs::path& database_folder) {
  std::map<std::pair<std::string, int>, ShardRun> runs;
  const fs::path shards = database_folder / kShardsFolderName;
  if (!fs::is_directory(shards)) return {};
  const std::regex pattern("(capture|track|segment)-([0-9]+)-of-([0-9]+)");
  for (const auto& entry : fs::directory_iterator(shards)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory() || !std::regex_match(name, m, pattern)) continue;
    const int count = std::stoi(m[3]);
    ShardRun& run = runs[{m[1], count}];
    run.kind = ShardKindFromName(m[1]);
    run.count = count;
    run.folders[std::stoi(m[2])] = entry.path();
  }
  std::vector<ShardRun> out;
  for (auto& [key, run] : runs) out.push_back(std::move(run));
  return out;
}

std::string MergeSummary::ToText() const {
  return fmt::format("merged {} shards of {}: {} sequences in {:.1f} s\n", shards, kind, sequences, seconds);
}

Json MergeSummary::ToJson() const {
  return {{"kind", kind}, {"shards", shards}, {"sequences", sequences}, {"seconds", seconds}};
}

namespace {

// The one run under DB/shards; InputError when there is none or several.
ShardRun TheRun(const fs::path& folder) {
  const std::vector<ShardRun> runs = FindShardRuns(folder);
  if (runs.empty()) throw InputError(folder.string(), "", "no shards to merge (no shards/<kind>-I-of-N folders)");
  if (runs.size() > 1) {
    std::vector<std::string> names;
    for (const ShardRun& r : runs) names.push_back(r.Name());
    throw InputError((folder / kShardsFolderName).string(), "",
                     fmt::format("holds shards of several runs ({}): merge one run at a time, remove the others",
                                 fmt::join(names, ", ")));
  }
  return runs.front();
}

// Every shard's manifest, in index order, checked: present, complete, and of the same run.
std::vector<ShardManifest> ReadCompleteShards(const fs::path& folder, const ShardRun& run) {
  std::vector<ShardManifest> manifests;
  for (int i = 0; i < run.count; ++i) {
    const ShardSpec spec{i, run.count};
    const fs::path shard = ShardFolder(folder, run.kind, spec);
    if (!run.folders.count(i))
      throw InputError(shard.string(), "", fmt::format("shard {} of the {} run is missing: run it (--shard {})",
                                                       spec.ToString(), run.Name(), spec.ToString()));
    ShardManifest m = ReadShardManifest(shard);
    if (m.kind != run.kind || m.spec.index != i || m.spec.count != run.count)
      throw InputError(shard.string(), kShardManifestFileName,
                       fmt::format("is shard {} of a {} run, not {} of the {} run", m.spec.ToString(),
                                   ShardKindName(m.kind), spec.ToString(), run.Name()));
    if (!m.complete)
      throw InputError(shard.string(), "", fmt::format("shard {} is incomplete (it was stopped or is still running): "
                                                       "rerun it (--shard {})", spec.ToString(), spec.ToString()));
    if (!fs::exists(shard / kCatalogFileName)) throw InputError(shard.string(), "", "shard has no catalog.sqlite");
    manifests.push_back(std::move(m));
  }
  return manifests;
}

// The shards agree with shard 0 on what they ran, and each did its own sequences.
void CheckSameRun(const std::vector<ShardManifest>& shards, const fs::path& folder) {
  const ShardManifest& first = shards.front();
  for (const ShardManifest& m : shards) {
    const fs::path shard = ShardFolder(folder, m.kind, m.spec);
    auto refuse = [&](const std::string& what) {
      throw InputError(shard.string(), "", fmt::format("shard {} {} than shard 0: it belongs to another run; remove it "
                                                       "and run it again", m.spec.ToString(), what));
    };
    if (m.calibration != first.calibration) refuse("has another calibration");
    if (m.actor != first.actor) refuse("was made with another actor (SHA-256 " + m.actor + ", shard 0's " + first.actor + ")");
    if (m.SettingsDigest() != first.SettingsDigest()) refuse("was run with other settings");
    if (m.database != first.database) refuse("is of another database");
    if (m.sequences != first.sequences) refuse("has another list of sequences");
    if (m.owned != OwnedSequences(m.sequences, m.spec))
      throw InputError((shard / kShardManifestFileName).string(), "owned", "not the shard's share of the sequences");
  }
}

// The catalog the shards merge into, checked against them; created for a capture into a new DB.
Database OpenTarget(const fs::path& folder, const ShardRun& run, const ShardManifest& first) {
  const bool exists = fs::exists(folder / kCatalogFileName);
  if (!exists && (run.kind != ShardKind::kCapture || !first.database.empty()))
    throw InputError(folder.string(), "", "no catalog.sqlite: the shards ran on a database that is no longer there");
  if (!exists) {
    const Database shard0 = Database::Open(ShardFolder(folder, run.kind, {0, run.count}), /*read_only=*/true);
    DatabaseCreateOptions create;
    create.cameras = shard0.Cameras();
    create.actor_name = shard0.actor_name();
    create.skeleton_joint_names = shard0.skeleton_joint_names();
    create.tracked = shard0.tracked();
    create.num_facets = shard0.num_facets();
    create.images = shard0.image_options();
    create.provenance = shard0.provenance();
    return Database::Create(folder, create);
  }
  Database db = Database::Open(folder, /*read_only=*/false);
  if (CalibrationDigest(db.Cameras()) != first.calibration)
    throw InputError(folder.string(), "", "has another calibration than the shards: they are of another database");
  const bool fresh = first.database.empty() && db.Sequences().empty();  // created by an interrupted merge
  if (!fresh && DatabaseFingerprint(db) != first.database)
    throw InputError(folder.string(), "",
                     fmt::format("is not the database the shards ran on (the {} run: another database, or this one "
                                 "changed since, e.g. by another merge): run the shards again", run.Name()));
  return db;
}

}  // namespace

MergeSummary MergeShards(const MergeOptions& options, const fs::path& folder) {
  Timer timer;
  const ShardRun run = TheRun(folder);
  VBC_CHECK(run.kind != ShardKind::kSegment || options.finish_run);  // MergeDatabaseShards merges segment runs
  const std::vector<ShardManifest> shards = ReadCompleteShards(folder, run);
  CheckSameRun(shards, folder);
  Database db = OpenTarget(folder, run, shards.front());
  auto shard_folder = [&](int i) { return ShardFolder(folder, run.kind, {i, run.count}); };

  // Files first (the catalog never references a file that is not there), then every row in one
  // transaction, sequences in the run's order.
  for (int i = 0; i < run.count; ++i) db.FoldShardFiles(shard_folder(i));
  MergeSummary summary;
  summary.kind = ShardKindName(run.kind);
  summary.shards = run.count;
  {
    Database::Transaction transaction(&db);
    const std::vector<std::string>& sequences = shards.front().sequences;
    for (size_t s = 0; s < sequences.size(); ++s) {
      db.FoldShardSequence(shard_folder(static_cast<int>(s) % run.count), sequences[s]);
      ++summary.sequences;
    }
    for (int i = 0; i < run.count; ++i) db.FoldShardMeta(shard_folder(i));
    if (options.finish_run) options.finish_run(shards.front(), &db);
    transaction.Commit();
  }
  if (!options.keep_shards) {
    for (int i = 0; i < run.count; ++i) fs::remove_all(shard_folder(i));
    std::error_code ec;
    fs::remove(folder / kShardsFolderName, ec);  // only when empty
  }
  summary.seconds = timer.ElapsedSeconds();
  VBC_LOG_INFO("{}: {}", folder.string(), summary.ToText());
  return summary;
}

}  // namespace vbc
