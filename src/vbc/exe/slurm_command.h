// `vbc slurm capture|track|segment|synth ARGS... --tasks N` (DESIGN.md §9, issue 27): the vbc
// command (`vbc studio capture`, `vbc track`, `vbc db segment`, `vbc synth`, with ARGS) as a Slurm
// job array of N tasks, task I running it with --shard I/N, and a job that depends on the array
// (--dependency=afterok) running `vbc db merge DB` (capture, track, segment) or `vbc synth
// --assemble -o OUT` (synth). The sbatch scripts and the jobs' logs go to TARGET/slurm/ (TARGET =
// the command's -o or --db; for segment the database, ARGS' first argument as in `vbc db segment
// DB ...`), submitted
// with `sbatch --parsable` unless --dry-run; jobs.json there records the job ids. Jobs run in the
// submitting folder (--chdir), so relative paths keep their meaning; the database and outputs
// must be on a filesystem every node shares. `vbc slurm status TARGET` shows each task's shard
// from the staging area (done, incomplete: running or killed, not started) and the final step.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vbc/util/json_io.h"

namespace vbc {

enum class SlurmKind { kCapture, kTrack, kSegment, kSynth };
const char* SlurmKindName(SlurmKind kind);           // "capture", "track", "segment", "synth"
SlurmKind SlurmKindFromName(const std::string& name);  // InputError listing the names

struct SlurmOptions {
  SlurmKind kind = SlurmKind::kCapture;
  std::vector<std::string> args;  // the vbc command's own arguments, without --shard
  int tasks = 1;                  // array tasks = shards, 1..10000
  std::string partition;          // --partition (empty: the cluster's default)
  std::string time;               // --time per task, e.g. 1:00:00 (empty: the partition's)
  std::string mem;                // --mem per task, e.g. 4G (empty: the partition's)
  int cpus_per_task = 0;          // --cpus-per-task (0: unset); vbc uses that many threads
  bool dry_run = false;           // write the scripts only
  std::filesystem::path vbc;      // the vbc binary the jobs run (default: this one)
};

struct SlurmSubmission {
  std::filesystem::path target, folder;  // the command's output and TARGET/slurm
  std::filesystem::path array_script, final_script;
  std::string array_job, final_job;      // job ids; empty with --dry-run
  std::string ToText() const;
  Json ToJson() const;
};

// Writes the scripts (atomically) and, unless dry_run, submits them. InputError when ARGS name no
// output (-o / --db; for segment, no database first), hold --shard, or sbatch is missing or refuses a script (its message).
SlurmSubmission SubmitSlurm(const SlurmOptions& options);

// The progress of the run in `target` (its slurm/jobs.json and staging area).
Json SlurmStatus(const std::filesystem::path& target);
std::string SlurmStatusText(const Json& status);

// `vbc slurm capture|track|segment|synth`: submits (or with dry_run writes) and prints the jobs.
int SlurmSubmitCommand(const SlurmOptions& options);

struct SlurmStatusArgs {
  std::string target;  // the run's database or synth output folder
  bool json = false;
};
// `vbc slurm status TARGET`: prints the run's progress.
int SlurmStatusCommand(const SlurmStatusArgs& args);

}  // namespace vbc
