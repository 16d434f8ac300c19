#include "vbc/exe/slurm_command.h"

#include <fmt/format.h>

#include <cstdio>
#include <iostream>
#include <unistd.h>

#include "vbc/database/catalog.h"
#include "vbc/database/shard.h"
#include "vbc/exe/command_helpers.h"
#include "vbc/synthesis/synth_shards.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/output_folder.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

constexpr const char* kSlurmFolderName = "slurm";
constexpr const char* kJobsFileName = "jobs.json";

// 'text' for bash, single quotes escaped.
std::string Quote(const std::string& text) {
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The value of the first of `flags` in `args` ("-o X", "--output X" or "--output=X"), or "".
std::string FlagValue(const std::vector<std::string>& args, const std::vector<std::string>& flags) {
  for (size_t i = 0; i < args.size(); ++i) {
    for (const std::string& f : flags) {
      if (args[i] == f && i + 1 < args.size()) return args[i + 1];
      if (args[i].starts_with(f + "=")) return args[i].substr(f.size() + 1);
    }
  }
  return "";
}

// The vbc command line of the array's tasks (before --shard) and of the final job.
std::vector<std::string> TaskCommand(SlurmKind kind) {
  switch (kind) {
    case SlurmKind::kCapture: return {"studio", "capture"};
    case SlurmKind::kTrack: return {"track"};
    case SlurmKind::kSegment: return {"db", "segment"};
    case SlurmKind::kSynth: return {"synth"};
  }
  return {};
}

std::vector<std::string> FinalCommand(const SlurmOptions& o, const fs::path& target) {
  if (o.kind != SlurmKind::kSynth) return {"db", "merge", target.string()};
  std::vector<std::string> c = {"synth", "--assemble", "-o", target.string()};
  for (const char* passed : {"--no-video", "--overwrite"})
    if (std::find(o.args.begin(), o.args.end(), passed) != o.args.end()) c.push_back(passed);
  return c;
}

// The run's target: the command's --db (track), its database DB, the first argument as in
// `vbc db segment DB ...` (segment), or its -o; InputError when absent.
std::string Target(const SlurmOptions& o) {
  if (o.kind == SlurmKind::kSegment) {
    if (o.args.empty() || o.args.front().starts_with("-"))
      throw InputError("vbc slurm segment: the database is required first, as in vbc db segment DB ...");
    return o.args.front();
  }
  const bool track = o.kind == SlurmKind::kTrack;
  const std::string target = FlagValue(o.args, track ? std::vector<std::string>{"--db"} : std::vector<std::string>{"-o", "--output"});
  if (target.empty())
    throw InputError(fmt::format("vbc slurm {}: the command's {} is required", SlurmKindName(o.kind), track ? "--db" : "-o"));
  return target;
}

std::string Header(const SlurmOptions& o, const std::string& name, const fs::path& log) {
  std::string h = "#!/bin/bash\n";
  h += fmt::format("#SBATCH --job-name={}\n#SBATCH --output={}\n#SBATCH --chdir={}\n", name, log.string(),
                   fs::current_path().string());
  if (!o.partition.empty()) h += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.time.empty()) h += "#SBATCH --time=" + o.time + "\n";
  if (!o.mem.empty()) h += "#SBATCH --mem=" + o.mem + "\n";
  if (o.cpus_per_task > 0) h += fmt::format("#SBATCH --cpus-per-task={}\n", o.cpus_per_task);
  return h;
}

std::string CommandLine(const SlurmOptions& o, const std::vector<std::string>& command) {
  std::string line = Quote(o.vbc.string()) + " --threads \"${SLURM_CPUS_PER_TASK:-0}\"";
  for (const std::string& a : command) line += " " + Quote(a);
  return line;
}

void WriteScript(const fs::path& path, const std::string& text) {
  WriteBytesAtomically(path, text);
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
}

// `sbatch --parsable ARGS SCRIPT` -> the job id; InputError with sbatch's output when it fails.
std::string Sbatch(const std::string& args, const fs::path& script) {
  const std::string command = fmt::format("sbatch --parsable {} {} 2>&1", args, Quote(script.string()));
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) throw InputError("cannot run sbatch");
  std::string out;
  char buffer[256];
  while (std::fgets(buffer, sizeof buffer, pipe)) out += buffer;
  const int status = ::pclose(pipe);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  if (status != 0 || out.empty() || out.find_first_not_of("0123456789;") != std::string::npos)
    throw InputError(script.string(), "", fmt::format("sbatch failed (exit status {}): {}", status,
                                                      out.empty() ? "no output (is Slurm installed? use --dry-run)" : out));
  return out.substr(0, out.find(';'));
}

// The shards a database run stages (not synth).
ShardKind ShardKindOf(SlurmKind kind) {
  switch (kind) {
    case SlurmKind::kCapture: return ShardKind::kCapture;
    case SlurmKind::kTrack: return ShardKind::kTrack;
    case SlurmKind::kSegment: return ShardKind::kSegment;
    case SlurmKind::kSynth: break;
  }
  throw LogicError("vbc slurm synth stages frame ranges, not database shards");
}

}  // namespace

const char* SlurmKindName(SlurmKind kind) {
  switch (kind) {
    case SlurmKind::kCapture: return "capture";
    case SlurmKind::kTrack: return "track";
    case SlurmKind::kSegment: return "segment";
    case SlurmKind::kSynth: return "synth";
  }
  return "?";
}

SlurmKind SlurmKindFromName(const std::string& name) {
  for (SlurmKind k : {SlurmKind::kCapture, SlurmKind::kTrack, SlurmKind::kSegment, SlurmKind::kSynth})
    if (name == SlurmKindName(k)) return k;
  throw InputError(fmt::format("vbc slurm '{}': expected capture, track, segment or synth", name));
}

std::string SlurmSubmission::ToText() const {
  if (array_job.empty()) return fmt::format("wrote {} and {} (not submitted: --dry-run)\n", array_script.string(), final_script.string());
  return fmt::format("submitted job array {} ({}) and job {} ({}) after it; vbc slurm status {}\n", array_job,
                     array_script.string(), final_job, final_script.string(), target.string());
}

Json SlurmSubmission::ToJson() const {
  return {{"target", target.string()},   {"array_script", array_script.string()}, {"final_script", final_script.string()},
          {"array_job", array_job},      {"final_job", final_job}};
}

SlurmSubmission SubmitSlurm(const SlurmOptions& options) {
  SlurmOptions o = options;
  if (o.tasks < 1 || o.tasks > 10000) throw InputError(fmt::format("--tasks {}: must be in 1..10000", o.tasks));
  if (FlagValue(o.args, {"--shard"}) != "") throw InputError("vbc slurm: drop --shard, each array task adds its own");
  const std::string target = Target(o);
  if (o.vbc.empty()) o.vbc = fs::read_symlink("/proc/self/exe");
  SlurmSubmission s;
  s.target = fs::absolute(target);
  s.folder = s.target / kSlurmFolderName;
  CreateFolder(s.folder);
  const std::string kind = SlurmKindName(o.kind);
  std::vector<std::string> task = TaskCommand(o.kind);
  task.insert(task.end(), o.args.begin(), o.args.end());
  task.push_back("--shard");
  s.array_script = s.folder / (kind + "-array.sbatch");
  s.final_script = s.folder / (kind + (o.kind == SlurmKind::kSynth ? "-assemble.sbatch" : "-merge.sbatch"));
  WriteScript(s.array_script, Header(o, "vbc-" + kind, s.folder / (kind + "-%a.log")) +
                                  fmt::format("#SBATCH --array=0-{}\nset -euo pipefail\nexec {} \"${{SLURM_ARRAY_TASK_ID}}/{}\"\n",
                                              o.tasks - 1, CommandLine(o, task), o.tasks));
  WriteScript(s.final_script, Header(o, "vbc-" + kind + "-final", s.folder / (kind + "-final.log")) +
                                  "set -euo pipefail\nexec " + CommandLine(o, FinalCommand(o, s.target)) + "\n");
  if (!o.dry_run) {
    s.array_job = Sbatch("", s.array_script);
    s.final_job = Sbatch("--dependency=afterok:" + s.array_job, s.final_script);
  }
  Json jobs = s.ToJson();
  jobs["kind"] = kind;
  jobs["tasks"] = o.tasks;
  WriteJsonFile(s.folder / kJobsFileName, jobs);
  return s;
}

Json SlurmStatus(const fs::path& target) {
  const fs::path jobs_file = target / kSlurmFolderName / kJobsFileName;
  if (!fs::exists(jobs_file)) throw InputError(target.string(), "", "no slurm/jobs.json: not a folder vbc slurm wrote to");
  Json status = ReadJsonFile(jobs_file);
  const std::string source = jobs_file.string();
  const SlurmKind kind = SlurmKindFromName(GetJsonField<std::string>(status, "kind", source));
  const int tasks = static_cast<int>(GetJsonInt(status, "tasks", source, 1, 10000));
  Json states = Json::array();
  int done = 0;
  for (int i = 0; i < tasks; ++i) {
    const ShardSpec spec{i, tasks};
    std::string state = "not started";
    if (kind == SlurmKind::kSynth) {
      const fs::path block = SynthShardFolder(target, spec);
      if (fs::exists(block)) state = ResultWrittenBy(block) == "vbc synth" && !fs::exists(block / kUnfinishedMarker) ? "done" : "incomplete";
    } else {
      const fs::path shard = ShardFolder(target, ShardKindOf(kind), spec);
      if (fs::exists(shard / kShardManifestFileName)) state = ReadShardManifest(shard).complete ? "done" : "incomplete";
    }
    done += state == "done";
    states.push_back(state);
  }
  // Finished: no staging area left, and the result written since the submission (a tracking or
  // segmentation runs on a database whose catalog was there before).
  const fs::path result = target / (kind == SlurmKind::kSynth ? "summary.json" : kCatalogFileName);
  std::error_code ec;
  const bool finished = !fs::exists(target / kShardsFolderName) && fs::exists(result) &&
                        fs::last_write_time(result, ec) >= fs::last_write_time(jobs_file, ec) && !ec;
  status["shards"] = states;
  status["done"] = done;
  status["final"] = finished ? (kind == SlurmKind::kSynth ? "assembled" : "merged") : "waiting";
  return status;
}

std::string SlurmStatusText(const Json& status) {
  const bool finished = status["final"] != "waiting";
  const std::string array_job = status.value("array_job", ""), final_job = status.value("final_job", "");
  const std::string jobs = array_job.empty() ? "not submitted" : fmt::format("jobs {} and {}", array_job, final_job);
  std::string s = fmt::format("{} in {} tasks ({}): ", status["kind"].get<std::string>(), status["tasks"].get<int>(), jobs);
  if (finished) return s + status["final"].get<std::string>() + "\n";
  s += fmt::format("{} of {} shards done, {}\n", status["done"].get<int>(), status["tasks"].get<int>(), "merge or assembly waiting");
  for (size_t i = 0; i < status["shards"].size(); ++i)
    s += fmt::format("  shard {}/{}: {}\n", i, status["tasks"].get<int>(), status["shards"][i].get<std::string>());
  return s;
}

int SlurmSubmitCommand(const SlurmOptions& options) {
  std::cout << SubmitSlurm(options).ToText();
  return 0;
}

int SlurmStatusCommand(const SlurmStatusArgs& args) {
  const Json status = SlurmStatus(args.target);
  PrintJsonOrText(args.json, status, SlurmStatusText(status));
  return 0;
}

}  // namespace vbc
