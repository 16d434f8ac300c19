#include "vbc/pipeline/segment_database.h"

#include <fmt/format.h>

#include "vbc/database/catalog.h"
#include "vbc/pipeline/main_light.h"
#include "vbc/pipeline/segment_run.h"
#include "vbc/util/exception.h"
#include "vbc/util/progress.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

const char* PriorModeName(PriorMode mode) {
  switch (mode) {
    case PriorMode::kAuto: return "auto";
    case PriorMode::kOn: return "on";
    case PriorMode::kOff: return "off";
  }
  return "?";
}

PriorMode PriorModeFromName(const std::string& name) {
  for (PriorMode m : {PriorMode::kAuto, PriorMode::kOn, PriorMode::kOff})
    if (name == PriorModeName(m)) return m;
  throw InputError("", "--prior", fmt::format("'{}' is not one of auto, on, off", name));
}

void SegmentDatabaseOptions::Check() const {
  if (median_frames < 3) VBC_THROW_INPUT("--median-frames {} must be >= 3", median_frames);
  segmentation.Check();
}

nlohmann::json SequenceSegmentSummary::ToJson() const {
  return {{"name", name},
          {"frames", frames},
          {"used_prior", used_prior},
          {"prior", prior},
          {"mean_foreground", mean_foreground},
          {"mean_noise_sigma", mean_noise_sigma},
          {"mean_change_iou", mean_change_iou},
          {"cameras_without_actor", cameras_without_actor},
          {"seconds", seconds}};
}

std::string SegmentDatabaseSummary::ToText() const {
  std::string s = fmt::format("plates: {}\n", plates);
  for (const SequenceSegmentSummary& q : sequences) {
    s += fmt::format("  {:<28} {:>4} frames  prior {:<9}  foreground {:5.2f}%  noise {:.1f}  IoU with the old masks {:.3f}\n",
                     q.name, q.frames, q.prior, 100 * q.mean_foreground, q.mean_noise_sigma,
                     q.mean_change_iou);
    if (!q.cameras_without_actor.empty())
      s += fmt::format("    no actor found in camera(s) {}\n", fmt::join(q.cameras_without_actor, ", "));
  }
  if (main_light.contains("direction")) {
    const std::vector<double> d = main_light["direction"].get<std::vector<double>>();
    s += fmt::format("main light (from the actor's shadows): toward ({:.3f}, {:.3f}, {:.3f}), {} time steps, spread {:.1f} deg\n",
                     d[0], d[1], d[2], main_light["time_steps"].get<int>(), main_light["spread_deg"].get<double>());
  }
  if (already_segmented > 0) s += fmt::format("{} sequence(s) segmented by an earlier run of the shard\n", already_segmented);
  s += fmt::format("segmented {} sequence(s) in {:.1f} s\n", sequences.size(), seconds);
  return s;
}

nlohmann::json SegmentDatabaseSummary::ToJson() const {
  nlohmann::json seqs = nlohmann::json::array();
  for (const SequenceSegmentSummary& q : sequences) seqs.push_back(q.ToJson());
  return {{"plates", plates}, {"sequences", seqs}, {"main_light", main_light}, {"already_segmented", already_segmented},
          {"seconds", seconds}};
}

SegmentDatabaseSummary SegmentDatabase(const SegmentDatabaseOptions& options, const fs::path& folder) {
  options.Check();
  if (options.shard.sharded()) return SegmentShard(options, folder);
  Timer timer;
  Database db = Database::Open(folder, /*read_only=*/false);
  const SegmentRun run = PrepareSegmentRun(options, &db);
  int64_t total = 0;
  for (const SequenceInfo& s : run.sequences) total += s.num_frames;
  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  ProgressBar progress("segment", total, progress_options);

  SegmentDatabaseSummary summary;
  summary.plates = run.plates_source;
  for (const SequenceInfo& s : run.sequences) summary.sequences.push_back(SegmentSequence(run, s, db, &db, &progress));
  progress.Finish();
  // The main light, over the votes of all the sequences segmented with the tracked mesh.
  if (run.use_prior) {
    std::vector<std::string> names;
    for (const SequenceInfo& s : run.sequences) names.push_back(s.name);
    summary.main_light = WriteMainLight(names, &db);
  }
  summary.seconds = timer.ElapsedSeconds();
  return summary;
}

}  // namespace vbc
