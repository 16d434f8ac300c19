// A database with a camera, and optionally some time steps, left out: what a held-out
// evaluation synthesizes from (`vbc eval holdout`), so that retrieval and synthesis cannot read
// the held-out camera's pixels (nor the held-out time steps') because they are not there.
//
// The subset has every other camera (in order), every sequence with its tracked and true poses,
// retrieval data, images, masks and plates, and the actor.glb. A sequence with held-out frames
// [a, b) becomes its part before ("<name>", frames 0..a-1) and its part after ("<name>_after",
// frames b..n-1, renumbered from 0); an empty part is left out.
#pragma once

#include <filesystem>
#include <string>

namespace vbc {

struct SubsetOptions {
  std::string exclude_camera;        // camera name; empty = keep every camera
  std::string holdout_sequence;      // sequence whose frames [holdout_begin, holdout_end) go
  int holdout_begin = 0, holdout_end = 0;  // empty range = none
  bool quiet = false;                // no progress bar
};

struct SubsetSummary {
  int cameras = 0, sequences = 0, frames = 0;
};

// Writes the subset of the tracked database `database` into `output` (created; must not hold a
// database). InputError for an untracked database, an unknown camera or sequence, or a range
// outside the sequence.
SubsetSummary WriteDatabaseSubset(const SubsetOptions& options, const std::filesystem::path& database,
                                  const std::filesystem::path& output);

}  // namespace vbc
