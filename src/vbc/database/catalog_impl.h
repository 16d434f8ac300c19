// Private to the database stage: the state behind Database (shared by catalog.cc and
// catalog_frames.cc). Not installed, not included by other stages.
#pragma once

#include <mutex>
#include <set>

#include "vbc/database/catalog.h"
#include "vbc/database/sqlite.h"
#include "vbc/util/exception.h"

namespace vbc {

// "sequence 3 frame 12 camera 1": a catalog row in messages.
inline std::string RowPlace(int sequence_id, int frame, int camera = -1) {
  return camera < 0 ? fmt::format("sequence {} frame {}", sequence_id, frame)
                    : fmt::format("sequence {} frame {} camera {}", sequence_id, frame, camera);
}

inline Json ParseMeta(const std::string& text, const std::string& key, const std::string& source) {
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {
    throw InputError(source, "meta '" + key + "'", std::string("not JSON: ") + e.what());
  }
}

inline bool AllFinite(const JointArrayF& joints) {
  for (const Vec3f& p : joints)
    if (!p.allFinite()) return false;
  return true;
}

struct Database::Impl {
  std::filesystem::path folder;
  std::string catalog;  // path of catalog.sqlite, for messages
  bool read_only = true;
  int format_version = 0;
  std::unique_ptr<SqliteConnection> sql;
  std::vector<Camera> cameras;
  bool tracked = false;
  int num_facets = 0;
  std::string actor_name;
  std::vector<std::string> joint_names;
  ImageStoreOptions image_options;
  Json provenance;
  std::string actor_digest;  // "" = unknown (meta has no actor_digest)
  std::unique_ptr<ImageStore> store;
  int lock_fd = -1;
  std::set<int> mp4_sequences_reset;  // incomplete mp4 sequences restarted by this process
  mutable std::recursive_mutex mutex;

  ~Impl() {
    store.reset();
    sql.reset();
    if (lock_fd >= 0) ::close(lock_fd);  // releases the flock
  }

  // Reads the meta rows into the fields above (catalog.cc); InputError on a wrong value type.
  void LoadMeta();

  std::string MetaValue(const std::string& key) {
    SqliteStatement& s = sql->Prepare("SELECT value FROM meta WHERE key = ?");
    s.Bind(1, key);
    if (!s.Step()) throw InputError(catalog, "", "meta has no key '" + key + "'");
    std::string value = s.Text(0);
    s.Reset();
    return value;
  }
  Json MetaJson(const std::string& key) { return ParseMeta(MetaValue(key), key, catalog); }
  bool HasMeta(const std::string& key) {
    SqliteStatement& s = sql->Prepare("SELECT 1 FROM meta WHERE key = ?");
    s.Bind(1, key);
    const bool found = s.Step();
    s.Reset();
    return found;
  }

  SequenceInfo ReadSequence(SqliteStatement& s) {
    SequenceInfo info;
    info.id = static_cast<int>(s.Int(0));
    info.name = s.Text(1);
    info.motion_source = s.Text(2);
    info.direction_deg = s.Double(3);
    info.num_frames = static_cast<int>(s.Int(4));
    info.fps = s.Double(5);
    info.complete = s.Int(6) != 0;
    info.provenance = ParseMeta(s.Text(7), "sequences.provenance", catalog);
    return info;
  }
  static constexpr const char* kSequenceColumns =
      "sequence_id, name, motion_source, direction_deg, num_frames, fps, complete, provenance";

  SequenceInfo GetSequence(int sequence_id) {
    SqliteStatement& s = sql->Prepare(fmt::format(
        "SELECT {} FROM sequences WHERE sequence_id = ?", kSequenceColumns));
    s.Bind(1, sequence_id);
    if (!s.Step()) throw InputError(catalog, "", fmt::format("no sequence with id {}", sequence_id));
    SequenceInfo info = ReadSequence(s);
    s.Reset();
    return info;
  }

  // Tracked once every frame of every sequence has a pose and every view its retrieval data.
  bool AllFramesTracked() {
    auto none = [&](const char* query) {
      SqliteStatement& s = sql->Prepare(query);
      s.Step();
      const bool zero = s.Int(0) == 0;
      s.Reset();
      return zero;
    };
    return none("SELECT COUNT(*) FROM frames WHERE joints IS NULL") &&
           none("SELECT COUNT(*) FROM frame_views WHERE registered_joints IS NULL");
  }

  void RequireWritable() const {
    if (read_only) throw InputError(folder.string(), "", "database is opened read-only");
  }

  // Image reference of a frame-view (InputError when absent).
  std::pair<std::string, std::string> Refs(int sequence_id, int frame, int camera) {
    SqliteStatement& s = sql->Prepare(
        "SELECT image_ref, mask_ref FROM frame_views "
        "WHERE sequence_id = ? AND frame_index = ? AND camera_index = ?");
    s.Bind(1, sequence_id).Bind(2, frame).Bind(3, camera);
    if (!s.Step())
      throw InputError(catalog, RowPlace(sequence_id, frame, camera), "no such frame-view");
    auto refs = std::make_pair(s.Text(0), s.Text(1));
    s.Reset();
    return refs;
  }
};

}  // namespace vbc
