// What a synthesis from a plan loads before its first frame, shared by `vbc synth` (RunSynth)
// and the Python module: the plan and its database (opened read-only), the actor, the query,
// the effective options (the main light and backdrop colour the database gives unless the user
// gave them), the background plates and the Synthesizer.
//
// Two steps, so that `vbc synth` checks its output folder between them: ResolveSynthPlan (which
// database), then SynthSetup (everything else).
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vbc/body/actor.h"
#include "vbc/database/catalog.h"
#include "vbc/query/query.h"
#include "vbc/retrieval/plan.h"
#include "vbc/synthesis/background_plate.h"
#include "vbc/synthesis/synth.h"
#include "vbc/util/json_io.h"

namespace vbc {

struct SynthSetupOptions {
  std::filesystem::path database;  // empty = the plan's
  std::filesystem::path actor;     // empty = DB/actor.glb
  std::string background;          // BackgroundPlate's spec; empty = the database's backdrop colour
  SynthOptions synth;
  // synth.scene.light_dir was given by the user; otherwise the main light and the floor height
  // `vbc db segment` estimated from the database's shadows are used when the database has them.
  bool shadow_light_given = false;
  // synth.scene.background_color was given by the user (else, without a background plate, the
  // database's backdrop colour is used).
  bool background_color_given = false;
};

// A plan and the database folder it is synthesized from.
struct SynthPlan {
  Plan plan;                        // ReadPlan
  std::filesystem::path file;       // relative paths in the plan resolve against its folder
  std::filesystem::path db_folder;  // `database` when given, else the plan's
};

// The plan in `file` (or `plan`, already read from `file`, which may then be empty for a plan held
// in memory whose paths are absolute) and its database folder: `database` when not empty
// (a warning when the plan names another), else the plan's. InputError naming the plan when it
// names none.
SynthPlan ResolveSynthPlan(Plan plan, const std::filesystem::path& file,
                           const std::filesystem::path& database);
SynthPlan ReadSynthPlan(const std::filesystem::path& file, const std::filesystem::path& database);

class SynthSetup {
 public:
  // Opens the database read-only, loads the actor (LoadDatabaseActor) and the plan's query,
  // fixes the effective options and builds the Synthesizer. InputError naming the file at fault.
  SynthSetup(const SynthSetupOptions& options, const SynthPlan& plan);
  SynthSetup(const SynthSetup&) = delete;
  SynthSetup& operator=(const SynthSetup&) = delete;
  ~SynthSetup();

  const Synthesizer& synthesizer() const { return *synthesizer_; }
  const SynthOptions& options() const { return synth_; }  // effective
  const Query& query() const { return query_; }
  const std::filesystem::path& db_folder() const { return db_folder_; }
  int num_frames() const { return synthesizer_->num_frames(); }

  // The target frames of `spec` ("a:b:step", empty = all; `flag` names it in errors), checked as
  // CheckFrames does.
  std::vector<int> Frames(const std::string& spec, const std::string& flag) const;
  // InputError when a frame is outside the plan or given twice, or a background plate that
  // synthesizing `frames` needs is missing (before any work is done).
  void CheckFrames(const std::vector<int>& frames) const;

  // Target frame t's background plate (empty = the options' colour).
  cv::Mat Background(int t) const { return background_.At(t); }

  // `frames` (checked), synthesized on all threads and finished (Synthesizer::SynthesizeFrames).
  void SynthesizeFrames(const std::vector<int>& frames,
                        const std::function<void(int64_t, FrameSynthResult&&)>& emit) const;

 private:
  std::filesystem::path db_folder_;
  Database database_;
  Actor actor_;
  std::filesystem::path query_file_;
  Query query_;
  QueryEvaluation evaluation_;
  SynthOptions synth_;
  BackgroundPlate background_;
  std::unique_ptr<Synthesizer> synthesizer_;
};

// A frame as `vbc synth` writes it: CV_8UC4 BGRA, the composite with the actor's alpha.
cv::Mat ComposeBgra(const FrameSynthResult& result);

}  // namespace vbc
