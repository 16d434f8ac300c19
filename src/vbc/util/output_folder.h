// Output folders of the commands that write frames (`vbc synth`, `vbc run`, `vbc studio render`):
// a rerun never leaves a mix of two results, and a command never writes into what it reads.
//
// A result folder holds the command's own files: frame_XXXXXX.png, video.mp4 and summary.json at
// the top, and every *.png of its own subfolders (synth: debug/; studio render: masks/,
// head_masks/, backdrop/). Other files (a plan.json beside the frames, a database in a subfolder)
// are never touched. summary.json names the command that wrote it (kWrittenByKey) and is written
// last, so a folder whose summary.json is missing holds no complete result.
//
// PrepareOutputFolder, before anything is written:
//  1. refuses an output folder that is, or is inside, one of the command's input folders;
//  2. refuses a folder holding another command's result (a ground truth for `vbc synth`), even
//     with --overwrite;
//  3. refuses a folder holding an earlier result of the same command unless `overwrite`, or unless
//     that result is unfinished (kUnfinishedMarker: the run was killed); otherwise removes an
//     unfinished result's own files, and moves a finished one's into the hidden .vbc-previous/,
//     which FinishOutputFolder removes and the next run restores when the new result stays
//     unfinished: a kill leaves the old result or the new one;
//  4. removes stale temporary files of the atomic writer (atomic_file.h) a killed run left;
//  5. marks the folder unfinished until FinishOutputFolder, so that readers (`vbc eval`, `vbc
//     compare`, `vbc report`) refuse a half-written result instead of scoring it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace vbc {

// summary.json's key naming the command that wrote the result ("vbc synth", "vbc studio render").
inline constexpr const char* kWrittenByKey = "written_by";
// File in an output folder while a command writes it; holds the command's name.
inline constexpr const char* kUnfinishedMarker = ".vbc-unfinished";

struct OutputFolderOptions {
  // The command, as summary.json's written_by names it: "vbc synth".
  std::string command;
  // The result's own subfolders, whose *.png files belong to the result.
  std::vector<std::string> subfolders;
  // Folders the command reads (database, background plates, ...): the output may be none of them
  // and inside none of them. Empty paths are ignored.
  std::vector<std::filesystem::path> inputs;
  // Replace an earlier result of the same command.
  bool overwrite = false;
};

struct OutputFolderSummary {
  int removed_files = 0;       // of an earlier result
  int removed_temporaries = 0; // stale temporary files of a killed run
};

// See above. InputError naming the folder (and the input, or the earlier result, and --overwrite).
// Creates the folder.
OutputFolderSummary PrepareOutputFolder(const OutputFolderOptions& options, const std::filesystem::path& folder);

// The checks of PrepareOutputFolder (1-3) alone, changing nothing: for a command that has other
// work to do before it writes.
void CheckOutputFolder(const OutputFolderOptions& options, const std::filesystem::path& folder);

// Removes the unfinished marker, then the result the new one replaced (.vbc-previous/); call
// after summary.json is written.
void FinishOutputFolder(const std::filesystem::path& folder);

// InputError naming both when the folder `output` is, or is inside, one of `inputs` (folders;
// empty ones ignored): a command never writes into what it reads.
void CheckOutsideInputs(const std::filesystem::path& output, const std::vector<std::filesystem::path>& inputs);

// The command that wrote the result in `folder`: summary.json's written_by, or for summaries
// written before that key, "vbc synth" (a "mode" and a "plan"), "vbc studio render" (a
// "studio_seed"), "vbc eval" ("modes" and "truth"), "vbc eval holdout" (format "vbc-holdout");
// "" without summary.json, "unknown" for another JSON.
std::string ResultWrittenBy(const std::filesystem::path& folder);

// InputError when `folder` holds an unfinished result (kUnfinishedMarker), or a summary.json of
// `vbc synth` or `vbc studio render` whose frame count differs from `num_frames` (frames of two
// runs mixed). For readers of result folders.
void CheckCompleteResult(const std::filesystem::path& folder, int num_frames);

// True for the names of the atomic writer's temporary files: ".<stem>.tmp<pid>-<n><ext>".
bool IsAtomicTemporaryName(const std::string& file_name);

}  // namespace vbc
