#include "vbc/synthesis/synth_setup.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>

#include "vbc/raster/image_alpha.h"
#include "vbc/database/plate_files.h"
#include "vbc/motion/resample.h"
#include "vbc/retrieval/plan_io.h"
#include "vbc/retrieval/retrieve.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/paths.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

// Names the plan in errors: its file, or "plan" for one held in memory.
std::string PlanSource(const fs::path& file) { return file.empty() ? "plan" : file.string(); }

// A path the plan names (relative ones against the plan's folder); empty when it names none.
fs::path PlanPath(const std::string& path, const fs::path& plan_file) {
  return path.empty() ? fs::path() : PathFromFile(plan_file, path);
}

fs::path QueryFile(const SynthPlan& plan) {
  const fs::path file = PlanPath(plan.plan.query, plan.file);
  if (file.empty()) throw InputError(PlanSource(plan.file), "", "names no query (field 'query')");
  return file;
}

// The main light `vbc db segment` estimated from the database's shadows (its segmentation
// records), when it did.
struct MainLight {
  Vec3d to_light;
  double floor_y = 0;
};
std::optional<MainLight> EstimatedMainLight(const Database& database) {
  for (const auto& [id, record] : database.Segmentations()) {
    if (!record.contains("main_light") || !record["main_light"].contains("direction")) continue;
    const Json& d = record["main_light"]["direction"];
    if (!d.is_array() || d.size() != 3 || !d[0].is_number() || !d[1].is_number() || !d[2].is_number()) continue;
    const Vec3d v(d[0].get<double>(), d[1].get<double>(), d[2].get<double>());
    const Json& floor = record["main_light"].value("floor_y", Json(0.0));
    const double floor_y = floor.is_number() ? floor.get<double>() : std::nan("");
    if (v.allFinite() && v.y() > 0.1 * v.norm() && std::isfinite(floor_y))
      return MainLight{v.normalized(), floor_y};
  }
  return std::nullopt;
}

// The options synthesis runs with: the user's, with the database's main light and backdrop
// colour where the user gave none.
SynthOptions EffectiveOptions(const SynthSetupOptions& options, const Database& database) {
  SynthOptions synth = options.synth;
  const std::string db = database.folder().string();
  if (!options.shadow_light_given) {
    if (const std::optional<MainLight> light = EstimatedMainLight(database)) {
      synth.scene.light_dir = light->to_light;
      synth.scene.floor_y = light->floor_y;
      VBC_LOG_INFO(
          "{}: the main light estimated from its shadows, toward ({:.3f}, {:.3f}, {:.3f}), floor "
          "at y = {:.3f} m",
          db, light->to_light.x(), light->to_light.y(), light->to_light.z(), light->floor_y);
    }
  }
  if (options.background.empty() && !options.background_color_given) {
    if (const std::optional<cv::Vec3b> colour = BackgroundColour(database)) {
      synth.scene.background_color = *colour;
      VBC_LOG_INFO(
          "{}: backdrop colour from its background (BGR {}, {}, {}); --background sets one", db,
          (*colour)[0], (*colour)[1], (*colour)[2]);
    }
  }
  return synth;
}

}  // namespace

SynthPlan ResolveSynthPlan(Plan plan, const fs::path& file, const fs::path& database) {
  SynthPlan resolved;
  resolved.file = file;
  const fs::path plan_database = PlanPath(plan.database, file);
  resolved.db_folder = database.empty() ? plan_database : database;
  if (resolved.db_folder.empty())
    throw InputError(PlanSource(file), "", "names no database; pass --db");
  if (!database.empty() && !plan_database.empty() &&
      fs::weakly_canonical(plan_database) != fs::weakly_canonical(database))
    VBC_LOG_WARN("{}: made for database {}, synthesizing from {}", PlanSource(file),
                 plan_database.string(), database.string());
  resolved.plan = std::move(plan);
  return resolved;
}

SynthPlan ReadSynthPlan(const fs::path& file, const fs::path& database) {
  return ResolveSynthPlan(ReadPlan(file), file, database);
}

SynthSetup::SynthSetup(const SynthSetupOptions& options, const SynthPlan& plan)
    : db_folder_(plan.db_folder),
      database_(Database::Open(plan.db_folder, /*read_only=*/true)),
      actor_(LoadDatabaseActor(database_, options.actor)),
      query_file_(QueryFile(plan)),
      query_(ReadQuery(query_file_)),
      evaluation_(EvaluateQuery(query_, actor_, query_file_.parent_path())),
      synth_(EffectiveOptions(options, database_)),
      background_(options.background, cv::Size(query_.width, query_.height), &synth_) {
  synthesizer_ = std::make_unique<Synthesizer>(synth_, database_, actor_, plan.plan, evaluation_,
                                               query_file_, PlanSource(plan.file));
}

SynthSetup::~SynthSetup() = default;

std::vector<int> SynthSetup::Frames(const std::string& spec, const std::string& flag) const {
  std::vector<int> frames;
  if (spec.empty()) {
    for (int t = 0; t < num_frames(); ++t) frames.push_back(t);
  } else {
    frames = FrameIndices(ParseFrameRange(spec, flag), num_frames(), "the plan");
  }
  CheckFrames(frames);
  return frames;
}

void SynthSetup::CheckFrames(const std::vector<int>& frames) const {
  std::set<int> seen;
  for (int t : frames) {
    if (t < 0 || t >= num_frames())
      VBC_THROW_INPUT("target frame {} is outside the plan's {} frames (0 to {})", t, num_frames(),
                      num_frames() - 1);
    if (!seen.insert(t).second) VBC_THROW_INPUT("target frame {} is asked for twice", t);
  }
  background_.CheckFolder(synthesizer_->FramesNeeded(frames));
}

void SynthSetup::SynthesizeFrames(
    const std::vector<int>& frames,
    const std::function<void(int64_t, FrameSynthResult&&)>& emit) const {
  CheckFrames(frames);
  synthesizer_->SynthesizeFrames(
      frames, [&](int t) { return background_.At(t); }, emit);
}

cv::Mat ComposeBgra(const FrameSynthResult& result) { return BgraWithAlpha(result.bgr, result.alpha); }

}  // namespace vbc
