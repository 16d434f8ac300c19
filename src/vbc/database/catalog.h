// The multi-view database (DESIGN.md §2, issue 3 item 4): a folder holding catalog.sqlite and the
// image files (image_store.h). `Database` is the one place vbc keeps the state of a database.
//
// Schema of catalog.sqlite (format version 1; blob layouts in blobs.h):
//   format_version(version INTEGER)                      one row
//   meta(key TEXT PRIMARY KEY, value TEXT)               JSON values: actor, skeleton_joint_names,
//                                                        tracked, image_format, jpeg_quality,
//                                                        num_facets, provenance, created_by,
//                                                        actor_digest (absent before issue 26)
//   cameras(camera_index INTEGER PRIMARY KEY, name TEXT UNIQUE, calibration TEXT)
//                                                        calibration = CameraToJson
//   sequences(sequence_id INTEGER PRIMARY KEY, name TEXT UNIQUE, motion_source TEXT,
//             direction_deg REAL, num_frames INTEGER, fps REAL, complete INTEGER,
//             provenance TEXT)
//   frames(sequence_id, frame_index, joints BLOB, pose BLOB)          tracked pose, NULL when the
//                                                        database is untracked; joints = the 16
//                                                        canonical joints in world, pose = the full
//                                                        skeleton pose
//   true_poses(sequence_id, frame_index, joints BLOB, pose BLOB)      the true pose, kept apart for
//                                                        evaluation (absent for real captures)
//   frame_views(sequence_id, frame_index, camera_index, image_ref TEXT, mask_ref TEXT,
//               registered_joints BLOB, registered_camera_center BLOB, visibility BLOB)
//                                                        retrieval data (registration.h); NULL when
//                                                        untracked; visibility NULL when
//                                                        num_facets = 0
//   segmentation_sequences(sequence_id INTEGER PRIMARY KEY, summary TEXT)
//                                                        how `vbc db segment` made the masks
//                                                        (absent until a database is segmented)
// Background plates are files (plates/<camera>.png, image_store.h), optional.
//
// Writing. One frame (all its views) is one transaction (or a caller's Transaction batches many).
// Its files are written atomically before the rows that reference them are committed, so a crash
// leaves at most unreferenced files and temporary files; Open() for writing removes the latter.
// Rewriting a frame replaces it (no duplicates). A rerun of a capture resumes by skipping frames
// that HasFrame() reports (and whole sequences whose SequenceInfo::complete is set). With mp4 storage a sequence's videos become final only in
// MarkSequenceComplete(); FindOrAddSequence() on an incomplete mp4 sequence clears its frames, so
// it is re-rendered from frame 0.
// One process writes a database at a time (an exclusive lock on catalog.sqlite.lock); any number
// read. Methods are thread-safe (one mutex); ReadImage/ReadMask decode outside it. WriteFrame
// encodes and writes the views' files in parallel (TBB).
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vbc/body/skeleton.h"
#include "vbc/camera/camera.h"
#include "vbc/database/blobs.h"
#include "vbc/database/image_store.h"
#include "vbc/database/registration.h"
#include "vbc/raster/visibility.h"
#include "vbc/util/json_io.h"

namespace vbc {

inline constexpr int kDatabaseFormatVersion = 1;
inline constexpr const char* kCatalogFileName = "catalog.sqlite";
// The actor (template mesh, skeleton, weights) a tracked database was captured with, as .glb
// (actor_gltf.h); written by `vbc studio capture`, read by retrieval.
inline constexpr const char* kDatabaseActorFileName = "actor.glb";
// When `vbc track` tracks with another actor (e.g. a template fitted by `vbc actor fit`), that
// actor becomes actor.glb and the one the database was filmed with (whose skeleton its true poses
// are of) is kept as this.
inline constexpr const char* kDatabaseCapturedActorFileName = "actor_captured.glb";

struct DatabaseCreateOptions {
  // Cameras of the rig, in index order; names unique and usable as folder names.
  std::vector<Camera> cameras;
  // Name of the actor (informational).
  std::string actor_name;
  // Joint names of the actor's skeleton; a stored pose has one rotation per joint. Required when
  // tracked.
  std::vector<std::string> skeleton_joint_names;
  // Whether frames carry tracked poses and retrieval data (false: e.g. an imported capture).
  bool tracked = true;
  // Number of mesh facets of the visibility bitsets; 0 = no visibility stored.
  int num_facets = 0;
  // Image storage (format, JPEG quality, ...).
  ImageStoreOptions images;
  // Free-form JSON: what made this database (command, versions, options).
  Json provenance = Json::object();

  // Throws InputError naming the field, the value and the rule.
  void Check() const;
};

struct SequenceInfo {
  int id = -1;                // assigned by the database
  std::string name;           // unique, usable as a folder name, e.g. "walk_dir090"
  std::string motion_source;  // "builtin:walk", a motion file, "import:<folder>"
  double direction_deg = 0;   // turn of the motion about +Y, degrees
  int num_frames = 0;         // frames the sequence has when complete, >= 1
  double fps = 0;             // frames per second, > 0
  bool complete = false;      // all frames written (and videos final)
  Json provenance = Json::object();
};

// A pose as stored: the 16 canonical joints in world and the full skeleton pose.
struct FramePose {
  JointArrayF joints_in_world;
  Pose pose;  // root translation + one rotation per skeleton joint
};

// One camera's view of a frame, as written.
struct FrameViewInput {
  cv::Mat image;  // CV_8UC3 BGR, the camera's size
  cv::Mat mask;   // CV_8UC1, the camera's size
  std::optional<RegisteredFrame> registered;  // required when tracked
  FacetBitset visible_facets;                 // num_facets bits when num_facets > 0
};

// One frame of a sequence, all cameras, as written.
struct FrameInput {
  int frame = 0;
  std::optional<FramePose> tracked;     // required when tracked, absent otherwise
  std::optional<FramePose> truth;       // optional true pose (virtual studio)
  std::vector<FrameViewInput> views;    // one per camera, in camera order
};

// One frame-view as stored (without the pixels).
struct FrameViewRecord {
  int sequence_id = -1, frame = -1, camera = -1;
  std::string image_ref, mask_ref;
  std::optional<RegisteredFrame> registered;
  FacetBitset visible_facets;  // empty when num_facets = 0
};

// Retrieval arrays of every stored frame-view, contiguous, ordered by (sequence, frame, camera).
struct FrameViewArrays {
  std::vector<int> sequence_ids, frames, cameras;  // one entry per frame-view
  std::vector<float> joints;          // size() x 16 x 3, registered joint positions
  std::vector<float> camera_centers;  // size() x 3, registered camera centres
  std::vector<uint64_t> visibility;   // size() x words_per_view (empty when num_facets = 0)
  int num_facets = 0;
  int words_per_view = 0;

  size_t size() const { return frames.size(); }
  const float* Joints(size_t i) const { return joints.data() + i * kNumCanonicalJoints * 3; }
  const float* CameraCenter(size_t i) const { return camera_centers.data() + i * 3; }
  const uint64_t* Visibility(size_t i) const { return visibility.data() + i * words_per_view; }
};

enum class PoseKind { kTracked, kTrue };

// ---- Tracked poses written by `vbc track` (tables tracking_sequences, tracking_frames) ----

// One tracked frame: its pose, the retrieval data of every view, and how well it fits.
struct TrackedFrameInput {
  int frame = 0;
  FramePose pose;
  std::vector<RegisteredFrame> registered;    // one per camera
  std::vector<FacetBitset> visible_facets;    // one per camera, the actor's face count each
  double residual = 0;                        // the tracker's final energy
  double confidence = 0;                      // [0, 1]: the mean silhouette IoU
  std::string status;                         // "tracked", "reinitialized", "unobserved", ...
};

// The actor a tracking used (its skeleton becomes the database's).
struct TrackingActor {
  std::string name;
  std::vector<std::string> joint_names;
  int num_facets = 0;
};

struct FrameTrackingRecord {
  int frame = 0;
  double residual = 0, confidence = 0;
  std::string status;
};

class Database {
 public:
  // Creates a new database in `folder` (created if needed). Throws InputError when it already
  // holds a catalog or the options are bad. The catalog is built in a temporary file and renamed.
  static Database Create(const std::filesystem::path& folder, const DatabaseCreateOptions& options);
  // Opens an existing database. InputError when there is no catalog, it is not a vbc catalog, or
  // its format version is newer than kDatabaseFormatVersion (naming the folder and both versions).
  // For writing: takes the writer lock and removes temporary files left by an interrupted run.
  // `durable` (writing only): fsync image files and SQLite commits, to survive power loss and not
  // only killed processes (ImageStoreOptions::durable; SQLite synchronous FULL instead of OFF).
  static Database Open(const std::filesystem::path& folder, bool read_only = true,
                       bool durable = false);
  // Opens for writing when the catalog exists (its cameras, tracking, facets and image format must
  // equal `options`, else InputError naming the difference), else creates it. For resumable runs.
  // Durability as options.images.durable.
  static Database OpenOrCreate(const std::filesystem::path& folder,
                               const DatabaseCreateOptions& options);

  Database(Database&&) noexcept;
  Database& operator=(Database&&) noexcept;
  ~Database();

  // ---- Description ----
  const std::filesystem::path& folder() const;
  bool read_only() const;
  int format_version() const;
  int NumCameras() const;
  const std::vector<Camera>& Cameras() const;
  bool tracked() const;
  int num_facets() const;
  const std::string& actor_name() const;
  const std::vector<std::string>& skeleton_joint_names() const;
  const ImageStoreOptions& image_options() const;
  Json provenance() const;
  // SHA-256 (64 hex digits, as `sha256sum` prints it) of actor.glb, the actor the frames were made
  // with (meta "actor_digest"); "" when unknown: a database made before vbc recorded it, or one
  // without an actor (an import).
  std::string actor_digest() const;
  // Records the digest of actor.glb once the file is written or replaced (capture, track).
  void RecordActorDigest(const std::string& sha256);

  // ---- Sequences ----
  // Returns the id of the sequence named info.name, adding it when absent. An existing sequence
  // must agree on motion_source, direction_deg, num_frames and fps (else InputError naming the
  // field). Idempotent; an incomplete mp4 sequence loses its frames (see above).
  int FindOrAddSequence(const SequenceInfo& info);
  std::vector<SequenceInfo> Sequences() const;
  SequenceInfo Sequence(int sequence_id) const;  // InputError when unknown
  std::optional<int> FindSequence(const std::string& name) const;
  // Marks a sequence complete after checking that all num_frames frames are stored; finalizes its
  // videos (mp4). Idempotent.
  void MarkSequenceComplete(int sequence_id);

  // ---- Frames ----
  // Writes one frame: files first, then its rows in one transaction (inside the caller's
  // Transaction when one is open). Replaces an existing frame. Throws InputError on inconsistent
  // input (view count, image sizes, tracked data present iff tracked, bitset sizes).
  void WriteFrame(int sequence_id, const FrameInput& frame);
  bool HasFrame(int sequence_id, int frame) const;
  std::vector<int> CompletedFrames(int sequence_id) const;  // ascending
  int FrameCount(int sequence_id) const;
  int64_t TotalFrameCount() const;
  int64_t TotalFrameViewCount() const;
  bool HasTruePoses() const;
  // Rows whose reference names no row ("3 frames row(s) of no sequence"): a sequences row deleted
  // by hand, a frame_views row of no frame or camera, ...; empty for a sound catalog.
  std::vector<std::string> DanglingRows() const;

  // Poses; nullopt when not stored (untracked database, or no true pose). InputError when the
  // frame does not exist.
  std::optional<FramePose> LoadFramePose(int sequence_id, int frame, PoseKind kind) const;
  // InputError when the frame-view does not exist or its blobs are malformed.
  FrameViewRecord LoadFrameView(int sequence_id, int frame, int camera) const;
  // Retrieval arrays of every frame-view. InputError for an untracked database.
  FrameViewArrays LoadAllFrameViews() const;

  // ---- Tracking (vbc track) ----
  // Writes the tracked poses of one whole sequence in one transaction: frames' poses, every
  // view's retrieval data, per-frame residual/confidence/status, and `summary` for the sequence.
  // The database takes `actor`'s skeleton and face count; another actor than the one already
  // tracked with is refused (InputError) unless no other sequence holds tracked poses. Once
  // every sequence is tracked, the database is tracked (retrieval can use it).
  void WriteTrackedSequence(int sequence_id, const std::vector<TrackedFrameInput>& frames,
                            const TrackingActor& actor, const Json& summary);
  // Sequences tracked by `vbc track`, with their summaries.
  std::vector<std::pair<int, Json>> TrackedSequences() const;
  std::vector<FrameTrackingRecord> LoadFrameTracking(int sequence_id) const;
  // Drops the tracked poses (from a capture or a tracking) with their retrieval data, of the
  // sequences `sequence_ids` (empty: all): the database becomes untracked. True poses stay.
  void ClearTrackedPoses(const std::vector<int>& sequence_ids = {});
  // The 16 canonical joints of a pose (without its full skeleton pose, so true poses read even
  // after a tracking with another skeleton); nullopt when not stored.
  std::optional<JointArrayF> LoadFrameJoints(int sequence_id, int frame, PoseKind kind) const;

  // ---- Masks and background plates (vbc db segment; catalog_masks.cc) ----
  // Replaces the mask of a stored frame-view (CV_8UC1, the camera's size, values 0/255) atomically;
  // its reference does not change. InputError when the frame-view does not exist or the mask's
  // size or type is wrong.
  void WriteMask(int sequence_id, int frame, int camera, const cv::Mat& mask);
  // Stores camera `camera`'s clean background plate (CV_8UC3, the camera's size).
  void WritePlate(int camera, const cv::Mat& plate);
  // The camera's stored plate, or an empty Mat when there is none.
  cv::Mat ReadPlate(int camera) const;
  // Records how a sequence's masks were made (table segmentation_sequences), replacing an
  // earlier record; and all records, by sequence id.
  void WriteSegmentation(int sequence_id, const Json& summary);
  std::vector<std::pair<int, Json>> Segmentations() const;

  // ---- Shards (vbc db merge; shard.h, catalog_merge.cc) ----
  // Fold a staged database (a shard's folder: a vbc database of its own) into this one. Meant to
  // run inside the caller's Transaction, files first (FoldShardFiles), then rows.
  // Links (or copies) every file of the shard's folder but its catalog and shard.json to the same
  // path here, atomically, replacing what is there.
  void FoldShardFiles(const std::filesystem::path& shard_folder);
  // The shard's rows of sequence `name` replace this database's in every table that has a
  // sequence_id column (tables this one lacks are created as the shard has them); a sequence this
  // database lacks is added (ids are given in the order of the calls, as a single run adds them).
  // InputError naming the shard's catalog when it has no such sequence.
  void FoldShardSequence(const std::filesystem::path& shard_folder, const std::string& name);
  // The shard's meta rows replace this database's (but "tracked", which is recomputed: every frame
  // has a pose and every view its retrieval data).
  void FoldShardMeta(const std::filesystem::path& shard_folder);

  // Pixels of a frame-view (BGR CV_8UC3 / CV_8UC1, the camera's size). Missing or undecodable
  // files throw InputError naming the file.
  cv::Mat ReadImage(int sequence_id, int frame, int camera) const;
  cv::Mat ReadMask(int sequence_id, int frame, int camera) const;
  // The image store (for readers that have the references already).
  const ImageStore& images() const;

  // Batches writes into one SQLite transaction: WriteFrame calls inside it commit together.
  // Without Commit() the destructor rolls everything back (files already written stay, unreferenced).
  class Transaction {
   public:
    explicit Transaction(Database* database);
    ~Transaction();
    Transaction(const Transaction&) = delete;
    Transaction& operator=(const Transaction&) = delete;
    void Commit();

   private:
    Database* database_;
    bool done_ = false;
  };

  struct Impl;

 private:
  explicit Database(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vbc
