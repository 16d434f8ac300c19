#include "vbc/database/db_subset.h"

#include <algorithm>

#include <fmt/format.h>

#include "vbc/database/catalog.h"
#include "vbc/util/exception.h"
#include "vbc/util/sha256.h"
#include "vbc/util/progress.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

// One part of a source sequence: source frames [begin, end) as sequence `name`.
struct Part {
  SequenceInfo source;
  std::string name;
  int begin = 0, end = 0;
};

}  // namespace

SubsetSummary WriteDatabaseSubset(const SubsetOptions& options, const fs::path& database, const fs::path& output) {
  const Database db = Database::Open(database, /*read_only=*/true);
  if (!db.tracked()) throw InputError(database.string(), "", "is not tracked: track it first (vbc track)");
  // The cameras kept.
  std::vector<int> kept;
  std::vector<Camera> cameras;
  std::vector<std::string> names;
  for (int c = 0; c < db.NumCameras(); ++c) {
    names.push_back(db.Cameras()[c].name);
    if (db.Cameras()[c].name == options.exclude_camera) continue;
    kept.push_back(c);
    cameras.push_back(db.Cameras()[c]);
  }
  if (!options.exclude_camera.empty() && kept.size() == names.size())
    throw InputError(database.string(), "", fmt::format("no camera '{}' (the database has: {})", options.exclude_camera, fmt::join(names, ", ")));
  if (cameras.empty()) throw InputError(database.string(), "", "no camera would be left");

  // The sequences, split around the held-out frames.
  std::vector<Part> parts;
  bool found = options.holdout_sequence.empty();
  for (const SequenceInfo& s : db.Sequences()) {
    if (!s.complete) throw InputError(database.string(), fmt::format("sequence '{}'", s.name), "is incomplete");
    if (s.name != options.holdout_sequence || options.holdout_end <= options.holdout_begin) {
      parts.push_back({s, s.name, 0, s.num_frames});
      found |= s.name == options.holdout_sequence;
      continue;
    }
    found = true;
    if (options.holdout_begin < 0 || options.holdout_end > s.num_frames)
      throw InputError(database.string(), fmt::format("sequence '{}'", s.name),
                       fmt::format("held-out frames {}:{} outside its {} frames", options.holdout_begin, options.holdout_end, s.num_frames));
    if (options.holdout_begin > 0) parts.push_back({s, s.name, 0, options.holdout_begin});
    if (options.holdout_end < s.num_frames) parts.push_back({s, s.name + "_after", options.holdout_end, s.num_frames});
  }
  if (!found) throw InputError(database.string(), "", fmt::format("no sequence '{}'", options.holdout_sequence));
  if (parts.empty()) throw InputError(database.string(), "", "no frame would be left");

  DatabaseCreateOptions create;
  create.cameras = cameras;
  create.actor_name = db.actor_name();
  create.skeleton_joint_names = db.skeleton_joint_names();
  create.tracked = true;
  create.num_facets = db.num_facets();
  create.images = db.image_options();
  create.images.format = create.images.format == ImageFormat::kMp4 ? ImageFormat::kPng : create.images.format;
  create.provenance = {{"created_by", "vbc eval holdout"},
                       {"subset_of", fs::absolute(database).string()},
                       {"excluded_camera", options.exclude_camera},
                       {"holdout_sequence", options.holdout_sequence},
                       {"holdout_frames", fmt::format("{}:{}", options.holdout_begin, options.holdout_end)}};
  Database out = Database::Create(output, create);
  for (size_t k = 0; k < kept.size(); ++k) {
    const cv::Mat plate = db.ReadPlate(kept[k]);
    if (!plate.empty()) out.WritePlate(static_cast<int>(k), plate);
  }
  std::error_code ec;
  if (fs::exists(database / kDatabaseActorFileName)) fs::copy_file(database / kDatabaseActorFileName, output / kDatabaseActorFileName, ec);
  if (ec) throw InputError((output / kDatabaseActorFileName).string(), "", "cannot copy the actor: " + ec.message());
  if (fs::exists(output / kDatabaseActorFileName)) out.RecordActorDigest(FileSha256Hex(output / kDatabaseActorFileName));

  SubsetSummary summary;
  summary.cameras = static_cast<int>(cameras.size());
  int64_t total = 0;
  for (const Part& p : parts) total += p.end - p.begin;
  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  ProgressBar progress("subset", total, progress_options);
  for (const Part& p : parts) {
    SequenceInfo info = p.source;
    info.name = p.name;
    info.num_frames = p.end - p.begin;
    info.complete = false;
    info.provenance = {{"subset_of", p.source.name}, {"first_frame", p.begin}, {"source", p.source.provenance}};
    const int id = out.FindOrAddSequence(info);
    Database::Transaction transaction(&out);
    for (int f = p.begin; f < p.end; ++f) {
      FrameInput input;
      input.frame = f - p.begin;
      input.tracked = db.LoadFramePose(p.source.id, f, PoseKind::kTracked);
      input.truth = db.LoadFramePose(p.source.id, f, PoseKind::kTrue);
      for (int c : kept) {
        const FrameViewRecord record = db.LoadFrameView(p.source.id, f, c);
        FrameViewInput view;
        view.image = db.ReadImage(p.source.id, f, c);
        view.mask = db.ReadMask(p.source.id, f, c);
        view.registered = record.registered;
        view.visible_facets = record.visible_facets;
        input.views.push_back(std::move(view));
      }
      out.WriteFrame(id, input);
      progress.Advance();
    }
    transaction.Commit();
    out.MarkSequenceComplete(id);
    // How its masks were made (and the main light estimated from them) travels with them.
    for (const auto& [source_id, record] : db.Segmentations())
      if (source_id == p.source.id) out.WriteSegmentation(id, record);
    ++summary.sequences;
    summary.frames += info.num_frames;
  }
  progress.Finish();
  return summary;
}

}  // namespace vbc
