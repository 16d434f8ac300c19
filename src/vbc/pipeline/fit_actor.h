// `vbc actor fit`: a template actor adapted to the person a multi-view database shows (issue 23,
// item 3; the fit itself is tracking/actor_fit.h). Opens the database, chooses a few time steps
// spread over its sequences, reads their masks (and the user's 2D keypoints) as `vbc track` does,
// fits the template's bone lengths and girths, and writes the fitted actor (.glb, atomically),
// which `vbc track --actor` tracks the database with.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vbc/body/actor.h"
#include "vbc/tracking/actor_fit.h"

namespace vbc {

struct FitActorOptions {
  std::filesystem::path actor_file;   // the template (.glb or a rigged asset)
  std::filesystem::path output;       // the fitted actor (.glb)
  int frames = 4;                     // time steps fitted to, spread over the sequences, >= 1
  std::vector<std::string> sequences; // sequences the time steps come from (empty = all)
  // OpenPose-style keypoint JSON, one folder per camera (empty = none); they number the frames of
  // one sequence (choose it with `sequences` when the database has several).
  std::filesystem::path keypoints_dir;
  std::string keypoint_model = "auto";  // auto, body_25, body_25b, coco
  ActorFitOptions fit;
  bool quiet = false;                 // no progress bar
  // Throws InputError naming the option, the value and the rule.
  void Check() const;
};

struct FitActorSummary {
  std::string template_name;
  std::vector<std::string> frames;     // time steps fitted to, "sequence:frame"
  bool from_keypoints = false;         // the limbs started from triangulated keypoints
  ActorShape initial;                  // the shape the search started from
  ActorShape shape;                    // the fitted shape
  double iou_before = 0;               // mean silhouette IoU over the time steps, the template
  double iou_after = 0;                // the same, the fitted actor
  std::vector<double> iou_per_round;
  int evaluations = 0;                 // shape evaluations
  double height_factor = 1;            // the height search's choice
  std::vector<double> height_factors;  // the factors it tried, and their mismatch (mean 1 - IoU)
  std::vector<double> height_mismatch;
  double seconds = 0;
  std::string ToText() const;
  nlohmann::json ToJson() const;
};

// Fits the template in options.actor_file and writes options.output.
FitActorSummary FitActorToDatabase(const FitActorOptions& options,
                                   const std::filesystem::path& database_folder);

// The same with the template in memory (`source` names it in errors); the fitted actor is
// returned in `fitted` and nothing is written.
FitActorSummary FitActor(const FitActorOptions& options, const Actor& template_actor,
                         const std::string& source, const std::filesystem::path& database_folder,
                         Actor* fitted);

}  // namespace vbc
