#include "vbc/database/catalog.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <mutex>
#include <set>
#include <tbb/task_arena.h>

#include "vbc/camera/calibration_io.h"
#include "vbc/database/catalog_impl.h"
#include "vbc/database/sqlite.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/parallel.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

// Meta key of the actor's digest (absent in databases made before it was recorded: unknown).
constexpr const char* kActorDigestKey = "actor_digest";

constexpr const char* kSchema = R"sql(
CREATE TABLE format_version (version INTEGER NOT NULL);
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE cameras (
  camera_index INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  calibration TEXT NOT NULL);
CREATE TABLE sequences (
  sequence_id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  motion_source TEXT NOT NULL,
  direction_deg REAL NOT NULL,
  num_frames INTEGER NOT NULL,
  fps REAL NOT NULL,
  complete INTEGER NOT NULL DEFAULT 0,
  provenance TEXT NOT NULL);
CREATE TABLE frames (
  sequence_id INTEGER NOT NULL REFERENCES sequences(sequence_id),
  frame_index INTEGER NOT NULL,
  joints BLOB,
  pose BLOB,
  PRIMARY KEY (sequence_id, frame_index)) WITHOUT ROWID;
CREATE TABLE true_poses (
  sequence_id INTEGER NOT NULL,
  frame_index INTEGER NOT NULL,
  joints BLOB NOT NULL,
  pose BLOB NOT NULL,
  PRIMARY KEY (sequence_id, frame_index)) WITHOUT ROWID;
CREATE TABLE frame_views (
  sequence_id INTEGER NOT NULL,
  frame_index INTEGER NOT NULL,
  camera_index INTEGER NOT NULL REFERENCES cameras(camera_index),
  image_ref TEXT NOT NULL,
  mask_ref TEXT NOT NULL,
  registered_joints BLOB,
  registered_camera_center BLOB,
  visibility BLOB,
  PRIMARY KEY (sequence_id, frame_index, camera_index)) WITHOUT ROWID;
)sql";

// Takes the writer lock of the database in `folder` (an exclusive flock on catalog.sqlite.lock,
// released when the descriptor is closed): the descriptor, or InputError naming the folder when
// another process holds it.
int LockForWriting(const fs::path& folder) {
  const fs::path lock_path = folder / "catalog.sqlite.lock";
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(lock_path.string(), "", std::string("cannot open: ") + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    throw InputError(folder.string(), "", "database is being written by another process");
  }
  return fd;
}

// Writes the catalog of a new database into `folder` (under the writer lock).
void WriteNewCatalog(const fs::path& folder, const DatabaseCreateOptions& options) {
  const fs::path catalog = folder / kCatalogFileName;
  std::error_code ec;
  // Build the catalog in a temporary file, then rename: a crash never leaves half a catalog.
  const fs::path tmp = folder / fmt::format(".catalog.sqlite.tmp{}", ::getpid());
  fs::remove(tmp, ec);
  try {
    SqliteConnection sql(tmp.string(), /*read_only=*/false);
    SqliteTransaction transaction(&sql);
    sql.Exec(kSchema);
    sql.Prepare("INSERT INTO format_version (version) VALUES (?)")
        .Bind(1, kDatabaseFormatVersion)
        .Run();
    auto put = [&](const std::string& key, const Json& value) {
      sql.Prepare("INSERT INTO meta (key, value) VALUES (?, ?)").Bind(1, key).Bind(2, value.dump())
          .Run();
    };
    put("actor", options.actor_name);
    put("skeleton_joint_names", options.skeleton_joint_names);
    put("tracked", options.tracked);
    put("num_facets", options.num_facets);
    put("image_format", ImageFormatName(options.images.format));
    put("jpeg_quality", options.images.jpeg_quality);
    put("png_compression", options.images.png_compression);
    put("provenance", options.provenance);
    put("created_by", fmt::format("vbc (database format {})", kDatabaseFormatVersion));
    for (size_t i = 0; i < options.cameras.size(); ++i) {
      sql.Prepare("INSERT INTO cameras (camera_index, name, calibration) VALUES (?, ?, ?)")
          .Bind(1, static_cast<int64_t>(i))
          .Bind(2, options.cameras[i].name)
          .Bind(3, CameraToJson(options.cameras[i]).dump())
          .Run();
    }
    transaction.Commit();
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, catalog, ec);
  if (ec) throw InputError(catalog.string(), "", "cannot rename the new catalog: " + ec.message());
}

}  // namespace

// ---- Options -----------------------------------------------------------------------------------

void DatabaseCreateOptions::Check() const {
  if (cameras.empty()) throw InputError("database options: cameras is empty");
  std::set<std::string> names;
  for (size_t i = 0; i < cameras.size(); ++i) {
    cameras[i].Check(fmt::format("database camera {}", i));
    CheckStorageName(cameras[i].name, "camera");
    if (!names.insert(cameras[i].name).second)
      throw InputError(fmt::format("database options: camera name '{}' appears twice",
                                   cameras[i].name));
  }
  if (tracked && skeleton_joint_names.empty())
    throw InputError("database options: skeleton_joint_names is empty for a tracked database");
  if (num_facets < 0)
    throw InputError(fmt::format("database options: num_facets = {}: must be >= 0", num_facets));
  images.Check();
}

Database::Database(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Database::Database(Database&&) noexcept = default;
Database& Database::operator=(Database&&) noexcept = default;
Database::~Database() = default;

// ---- Meta --------------------------------------------------------------------------------------

void Database::Impl::LoadMeta() {
  try {
    actor_name = MetaJson("actor").get<std::string>();
    joint_names = MetaJson("skeleton_joint_names").get<std::vector<std::string>>();
    tracked = MetaJson("tracked").get<bool>();
    num_facets = MetaJson("num_facets").get<int>();
    image_options.format =
        ImageFormatFromName(MetaJson("image_format").get<std::string>());
    image_options.jpeg_quality = MetaJson("jpeg_quality").get<int>();
    image_options.png_compression = MetaJson("png_compression").get<int>();
    provenance = MetaJson("provenance");
    if (HasMeta(kActorDigestKey)) actor_digest = MetaJson(kActorDigestKey).get<std::string>();
  } catch (const Json::exception& e) {
    throw InputError(catalog, "meta", std::string("wrong value type: ") + e.what());
  }
}

// ---- Create / Open -----------------------------------------------------------------------------

namespace {

// Opens the database in `folder`; for writing with the writer lock `lock_fd` (owned from here on)
// or, when -1, taking it.
std::unique_ptr<Database::Impl> OpenImpl(const fs::path& folder, bool read_only, bool durable, int lock_fd) {
  auto impl = std::make_unique<Database::Impl>();
  impl->lock_fd = lock_fd;
  impl->folder = folder;
  impl->read_only = read_only;
  const fs::path catalog = folder / kCatalogFileName;
  impl->catalog = catalog.string();
  if (!fs::is_directory(folder)) throw InputError(folder.string(), "", "no such database folder");
  if (!fs::exists(catalog))
    throw InputError(folder.string(), "", "not a vbc database: no catalog.sqlite");

  // One writer at a time.
  if (!read_only && impl->lock_fd < 0) impl->lock_fd = LockForWriting(folder);

  // A crashed writer leaves a hot rollback journal that a read-only connection cannot roll back:
  // let a short read-write connection do it (SQLite only treats the journal as hot when no writer
  // holds the database, so this never disturbs a live writer).
  if (read_only && fs::exists(impl->catalog + "-journal")) {
    try {
      SqliteConnection recover(impl->catalog, /*read_only=*/false);
      recover.Exec("SELECT COUNT(*) FROM sqlite_master");
    } catch (const InputError& e) {
      VBC_LOG_WARN("{}: cannot roll back the journal of an interrupted write: {}", impl->catalog,
                   e.what());
    }
  }
  impl->sql = std::make_unique<SqliteConnection>(impl->catalog, read_only);
  SqliteConnection& sql = *impl->sql;
  if (!sql.TableExists("format_version"))
    throw InputError(impl->catalog, "", "not a vbc catalog (no format_version table)");
  {
    SqliteStatement& s = sql.Prepare("SELECT version FROM format_version");
    if (!s.Step()) throw InputError(impl->catalog, "", "format_version table is empty");
    impl->format_version = static_cast<int>(s.Int(0));
    s.Reset();
  }
  if (impl->format_version > kDatabaseFormatVersion) {
    throw InputError(folder.string(), "",
                     fmt::format("database format version {} is newer than this vbc supports "
                                 "(version {}); use a newer vbc",
                                 impl->format_version, kDatabaseFormatVersion));
  }
  if (impl->format_version < 1) {
    throw InputError(folder.string(), "",
                     fmt::format("invalid database format version {}", impl->format_version));
  }

  impl->LoadMeta();

  // Cameras.
  {
    SqliteStatement& s =
        sql.Prepare("SELECT camera_index, calibration FROM cameras ORDER BY camera_index");
    while (s.Step()) {
      const int index = static_cast<int>(s.Int(0));
      if (index != static_cast<int>(impl->cameras.size()))
        throw InputError(impl->catalog, "cameras", fmt::format("camera index {} out of order", index));
      impl->cameras.push_back(
          CameraFromJson(ParseMeta(s.Text(1), "cameras.calibration", impl->catalog),
                         impl->catalog, index));
    }
    s.Reset();
    if (impl->cameras.empty()) throw InputError(impl->catalog, "", "database has no cameras");
  }

  impl->image_options.durable = durable;
  impl->store = std::make_unique<ImageStore>(folder, impl->image_options);
  if (!read_only) {
    // Without durability a commit is not fsynced: still atomic for a killed process (the kernel
    // keeps its writes), not for a power loss.
    sql.Exec(durable ? "PRAGMA synchronous = FULL" : "PRAGMA synchronous = OFF");
    // Leftovers of an interrupted run: temporary image files and catalog builds.
    impl->store->RemoveTemporaryFiles();
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
      if (entry.path().filename().string().starts_with(".catalog.sqlite.tmp"))
        fs::remove(entry.path(), ec);
    }
  }
  return impl;
}

}  // namespace

Database Database::Create(const fs::path& folder, const DatabaseCreateOptions& options) {
  options.Check();
  const fs::path catalog = folder / kCatalogFileName;
  CreateFolder(folder);
  // Created under the writer lock, kept until the new database is open: of simultaneous creators
  // one builds the catalog, the others get the lock message (and none removes another's
  // half-built catalog, which opening for writing does to the leftovers of a killed run).
  const int lock_fd = LockForWriting(folder);
  try {
    if (fs::exists(catalog))
      throw InputError(folder.string(), "", "already holds a database (catalog.sqlite exists)");
    WriteNewCatalog(folder, options);
  } catch (...) {
    ::close(lock_fd);
    throw;
  }
  return Database(OpenImpl(folder, /*read_only=*/false, options.images.durable, lock_fd));
}

Database Database::Open(const fs::path& folder, bool read_only, bool durable) {
  return Database(OpenImpl(folder, read_only, durable, /*lock_fd=*/-1));
}

Database Database::OpenOrCreate(const fs::path& folder, const DatabaseCreateOptions& options) {
  options.Check();
  if (!fs::exists(folder / kCatalogFileName)) return Create(folder, options);
  Database db = Open(folder, /*read_only=*/false, options.images.durable);
  auto differ = [&](const std::string& what, const std::string& stored,
                    const std::string& requested) {
    throw InputError(folder.string(), "",
                     fmt::format("existing database has {} {}, this run asks for {}; use another "
                                 "folder or the same settings",
                                 what, stored, requested));
  };
  const Impl& impl = *db.impl_;
  if (impl.cameras.size() != options.cameras.size())
    differ("camera count", std::to_string(impl.cameras.size()),
           std::to_string(options.cameras.size()));
  for (size_t i = 0; i < impl.cameras.size(); ++i) {
    const Json stored = CameraToJson(impl.cameras[i]);
    const Json requested = CameraToJson(options.cameras[i]);
    if (stored != requested)
      differ(fmt::format("camera {}", i), stored.dump(), requested.dump());
  }
  if (impl.tracked != options.tracked)
    differ("tracked", impl.tracked ? "true" : "false", options.tracked ? "true" : "false");
  if (impl.num_facets != options.num_facets)
    differ("num_facets", std::to_string(impl.num_facets), std::to_string(options.num_facets));
  if (impl.image_options.format != options.images.format)
    differ("image format", ImageFormatName(impl.image_options.format),
           ImageFormatName(options.images.format));
  if (impl.joint_names != options.skeleton_joint_names)
    differ("skeleton joints", Json(impl.joint_names).dump(),
           Json(options.skeleton_joint_names).dump());
  return db;
}

// ---- Description -------------------------------------------------------------------------------

const fs::path& Database::folder() const { return impl_->folder; }
bool Database::read_only() const { return impl_->read_only; }
int Database::format_version() const { return impl_->format_version; }
int Database::NumCameras() const { return static_cast<int>(impl_->cameras.size()); }
const std::vector<Camera>& Database::Cameras() const { return impl_->cameras; }
bool Database::tracked() const { return impl_->tracked; }
int Database::num_facets() const { return impl_->num_facets; }
const std::string& Database::actor_name() const { return impl_->actor_name; }
const std::vector<std::string>& Database::skeleton_joint_names() const {
  return impl_->joint_names;
}
const ImageStoreOptions& Database::image_options() const { return impl_->image_options; }
Json Database::provenance() const { return impl_->provenance; }
std::string Database::actor_digest() const { return impl_->actor_digest; }

void Database::RecordActorDigest(const std::string& sha256) {
  std::lock_guard lock(impl_->mutex);
  impl_->RequireWritable();
  if (sha256.size() != 64 || sha256.find_first_not_of("0123456789abcdef") != std::string::npos)
    throw InputError(impl_->catalog, "meta 'actor_digest'", "'" + sha256 + "' is not a SHA-256 in hex");
  impl_->sql->Prepare("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)")
      .Bind(1, std::string(kActorDigestKey))
      .Bind(2, Json(sha256).dump())
      .Run();
  impl_->actor_digest = sha256;
}
const ImageStore& Database::images() const { return *impl_->store; }

// ---- Sequences ---------------------------------------------------------------------------------

int Database::FindOrAddSequence(const SequenceInfo& info) {
  std::lock_guard lock(impl_->mutex);
  impl_->RequireWritable();
  CheckStorageName(info.name, "sequence");
  if (info.num_frames < 1)
    throw InputError(fmt::format("sequence '{}': num_frames = {}: must be >= 1", info.name,
                                 info.num_frames));
  if (!(info.fps > 0) || !std::isfinite(info.fps))
    throw InputError(fmt::format("sequence '{}': fps = {}: must be > 0", info.name, info.fps));
  if (!std::isfinite(info.direction_deg))
    throw InputError(fmt::format("sequence '{}': direction_deg is not finite", info.name));

  SqliteConnection& sql = *impl_->sql;
  if (const std::optional<int> existing = FindSequence(info.name)) {
    const SequenceInfo stored = impl_->GetSequence(*existing);
    auto differ = [&](const char* field, const std::string& a, const std::string& b) {
      throw InputError(impl_->catalog, "sequence '" + info.name + "'",
                       fmt::format("exists with {} {}, this run asks for {}", field, a, b));
    };
    if (stored.motion_source != info.motion_source)
      differ("motion_source", stored.motion_source, info.motion_source);
    if (std::abs(stored.direction_deg - info.direction_deg) > 1e-9)
      differ("direction_deg", fmt::format("{}", stored.direction_deg),
             fmt::format("{}", info.direction_deg));
    if (stored.num_frames != info.num_frames)
      differ("num_frames", std::to_string(stored.num_frames), std::to_string(info.num_frames));
    if (std::abs(stored.fps - info.fps) > 1e-9)
      differ("fps", fmt::format("{}", stored.fps), fmt::format("{}", info.fps));
    // An interrupted mp4 sequence restarts from frame 0 (its partial videos are gone).
    if (!stored.complete && impl_->image_options.format == ImageFormat::kMp4 &&
        impl_->mp4_sequences_reset.insert(*existing).second) {
      SqliteTransaction transaction(&sql);
      for (const char* table : {"frames", "true_poses", "frame_views"}) {
        sql.Prepare(fmt::format("DELETE FROM {} WHERE sequence_id = ?", table))
            .Bind(1, *existing)
            .Run();
      }
      transaction.Commit();
      impl_->store->DiscardVideos(info.name);
    }
    return *existing;
  }
  sql.Prepare(
         "INSERT INTO sequences (name, motion_source, direction_deg, num_frames, fps, complete, "
         "provenance) VALUES (?, ?, ?, ?, ?, 0, ?)")
      .Bind(1, info.name)
      .Bind(2, info.motion_source)
      .Bind(3, info.direction_deg)
      .Bind(4, info.num_frames)
      .Bind(5, info.fps)
      .Bind(6, info.provenance.dump())
      .Run();
  const int id = *FindSequence(info.name);
  impl_->mp4_sequences_reset.insert(id);
  return id;
}

std::optional<int> Database::FindSequence(const std::string& name) const {
  std::lock_guard lock(impl_->mutex);
  SqliteStatement& s = impl_->sql->Prepare("SELECT sequence_id FROM sequences WHERE name = ?");
  s.Bind(1, name);
  std::optional<int> id;
  if (s.Step()) id = static_cast<int>(s.Int(0));
  s.Reset();
  return id;
}

std::vector<SequenceInfo> Database::Sequences() const {
  std::lock_guard lock(impl_->mutex);
  SqliteStatement& s = impl_->sql->Prepare(
      fmt::format("SELECT {} FROM sequences ORDER BY sequence_id", Impl::kSequenceColumns));
  std::vector<SequenceInfo> sequences;
  while (s.Step()) sequences.push_back(impl_->ReadSequence(s));
  return sequences;
}

SequenceInfo Database::Sequence(int sequence_id) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->GetSequence(sequence_id);
}

void Database::MarkSequenceComplete(int sequence_id) {
  std::lock_guard lock(impl_->mutex);
  impl_->RequireWritable();
  const SequenceInfo info = impl_->GetSequence(sequence_id);
  if (info.complete) return;
  const int frames = FrameCount(sequence_id);
  if (frames != info.num_frames) {
    throw InputError(impl_->catalog, "sequence '" + info.name + "'",
                     fmt::format("cannot be marked complete: {} of {} frames are stored", frames,
                                 info.num_frames));
  }
  impl_->store->FinishVideos(info.name, info.num_frames);
  if (impl_->image_options.format == ImageFormat::kMp4) {
    for (const Camera& camera : impl_->cameras) {
      const std::string ref = impl_->store->ImageRef(info.name, camera.name, 0);
      if (!fs::exists(impl_->folder / ref))
        throw InputError((impl_->folder / ref).string(), "",
                         "video missing: the sequence was not written by this process; reopen "
                         "and re-render it");
    }
  }
  impl_->sql->Prepare("UPDATE sequences SET complete = 1 WHERE sequence_id = ?")
      .Bind(1, sequence_id)
      .Run();
}

// ---- Transaction -------------------------------------------------------------------------------

Database::Transaction::Transaction(Database* database) : database_(database) {
  std::lock_guard lock(database_->impl_->mutex);
  database_->impl_->RequireWritable();
  database_->impl_->sql->Exec("BEGIN IMMEDIATE");
}

Database::Transaction::~Transaction() {
  if (done_) return;
  try {
    std::lock_guard lock(database_->impl_->mutex);
    database_->impl_->sql->Exec("ROLLBACK");
  } catch (const std::exception& e) {
    VBC_LOG_ERROR("{}", e.what());
  }
}

void Database::Transaction::Commit() {
  std::lock_guard lock(database_->impl_->mutex);
  database_->impl_->sql->Exec("COMMIT");
  done_ = true;
}

}  // namespace vbc
