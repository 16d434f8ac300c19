#include "vbc/util/output_folder.h"

#include <fmt/format.h>

#include <algorithm>
#include <regex>

#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/file_read.h"
#include "vbc/util/json_io.h"
#include "vbc/util/logging.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

constexpr const char* kSummaryFile = "summary.json";
constexpr const char* kVideoFile = "video.mp4";

// `path` absolute, with links and dots resolved as far as it exists.
fs::path Canonical(const fs::path& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  fs::path p = fs::weakly_canonical(absolute, ec);
  if (ec) return absolute.lexically_normal();
  if (!p.empty() && !p.has_filename()) p = p.parent_path();  // drop a trailing separator
  return p;
}

// `inner` is `outer` or lies inside it (both canonical).
bool IsSameOrInside(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

bool HasPngExtension(const std::string& name) { return ToLower(fs::path(name).extension().string()) == ".png"; }

// A frame of the result at the top of its folder: frame_*.png.
bool IsFrameName(const std::string& name) { return name.rfind("frame_", 0) == 0 && HasPngExtension(name); }

// The result's files in `folder` (summary.json first, then video.mp4, then the *.png of the
// result: frame_*.png at the top, every visible *.png in its subfolders) and the atomic writer's
// temporary files there and in the subfolders.
struct FolderContents {
  std::vector<fs::path> result;
  std::vector<fs::path> temporaries;
  int frames = 0;  // frame_*.png at the top
  bool video = false, summary = false;
};

FolderContents ListContents(const OutputFolderOptions& options, const fs::path& folder) {
  FolderContents contents;
  std::vector<fs::path> images;
  auto scan = [&](const fs::path& dir, bool top) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      std::error_code type_ec;
      if (entry.is_directory(type_ec)) continue;
      if (IsAtomicTemporaryName(name)) {
        contents.temporaries.push_back(entry.path());
      } else if (top ? IsFrameName(name) : (name[0] != '.' && HasPngExtension(name))) {
        images.push_back(entry.path());
        if (top) ++contents.frames;
      }
    }
    if (ec) throw InputError(dir.string(), "", "cannot list folder: " + ec.message());
  };
  scan(folder, true);
  for (const std::string& sub : options.subfolders) scan(folder / sub, false);
  contents.summary = fs::is_regular_file(folder / kSummaryFile);
  contents.video = fs::is_regular_file(folder / kVideoFile);
  if (contents.summary) contents.result.push_back(folder / kSummaryFile);
  if (contents.video) contents.result.push_back(folder / kVideoFile);
  std::sort(images.begin(), images.end());
  contents.result.insert(contents.result.end(), images.begin(), images.end());
  return contents;
}

void Remove(const fs::path& path) {
  std::error_code ec;
  fs::remove(path, ec);
  if (ec) throw InputError(path.string(), "", "cannot remove the earlier result's file: " + ec.message());
}

// The command named by the folder's unfinished marker; "" without one.
std::string UnfinishedBy(const fs::path& folder) {
  const fs::path marker = folder / kUnfinishedMarker;
  std::error_code ec;
  if (!fs::exists(marker, ec)) return "";
  try {
    const std::string command = Trim(ReadFileToString(marker, 4096));
    return command.empty() ? "unknown" : command;
  } catch (const InputError&) {
    return "unknown";
  }
}

// "3 frames, video.mp4 and summary.json" for messages.
std::string Describe(const FolderContents& c) {
  std::vector<std::string> parts;
  if (c.frames > 0) parts.push_back(fmt::format("{} frame{}", c.frames, c.frames == 1 ? "" : "s"));
  if (c.video) parts.push_back(kVideoFile);
  if (c.summary) parts.push_back(kSummaryFile);
  if (parts.empty()) parts.push_back(fmt::format("{} image(s) in its subfolders", c.result.size()));
  return JoinNames(parts);
}

}  // namespace

bool IsAtomicTemporaryName(const std::string& file_name) {
  static const std::regex pattern(R"(^\..*\.tmp[0-9]+-[0-9]+[^/]*$)");
  return std::regex_match(file_name, pattern);
}

void CheckOutsideInputs(const fs::path& output, const std::vector<fs::path>& inputs) {
  const fs::path out = Canonical(output);
  for (const fs::path& input : inputs) {
    if (input.empty()) continue;
    const fs::path in = Canonical(input);
    if (!IsSameOrInside(out, in)) continue;
    throw InputError(output.string(), "",
                     fmt::format("{} the input folder {}, which the command reads: choose another output folder",
                                 out == in ? "is" : "is inside", input.string()));
  }
}

std::string ResultWrittenBy(const fs::path& folder) {
  const fs::path file = folder / kSummaryFile;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return "";
  Json summary;
  try {
    summary = ReadJsonFile(file);
  } catch (const InputError&) {
    return "unknown";
  }
  if (!summary.is_object()) return "unknown";
  if (summary.contains(kWrittenByKey) && summary[kWrittenByKey].is_string())
    return summary[kWrittenByKey].get<std::string>();
  // Summaries written before written_by.
  if (summary.contains("mode") && summary.contains("plan")) return "vbc synth";
  if (summary.contains("studio_seed")) return "vbc studio render";
  if (summary.contains("modes") && summary.contains("truth")) return "vbc eval";
  if (JsonStringIs(summary, "format", "vbc-holdout")) return "vbc eval holdout";
  return "unknown";
}

namespace {

// The checks of PrepareOutputFolder (1-3); the folder's contents when it exists.
struct Inspection {
  bool exists = false;
  bool unfinished = false;  // by the same command
  FolderContents contents;
};

Inspection Inspect(const OutputFolderOptions& options, const fs::path& folder) {
  VBC_CHECK(!options.command.empty());
  if (folder.empty()) throw InputError("", "-o", "the output folder is empty");
  CheckOutsideInputs(folder, options.inputs);
  Inspection inspection;
  std::error_code ec;
  if (fs::exists(folder, ec) && !fs::is_directory(folder, ec))
    throw InputError(folder.string(), "", "the output folder is a file");
  if (!fs::is_directory(folder, ec)) return inspection;
  inspection.exists = true;
  inspection.contents = ListContents(options, folder);
  const FolderContents& contents = inspection.contents;
  const std::string written_by = ResultWrittenBy(folder);
  const std::string unfinished_by = UnfinishedBy(folder);
  if (!written_by.empty() && written_by != options.command)
    throw InputError(folder.string(), "",
                     fmt::format("holds a result of {} ({}), not of {}: choose another output folder",
                                 written_by == "unknown" ? "another program" : written_by, Describe(contents),
                                 options.command));
  if (!unfinished_by.empty() && unfinished_by != options.command)
    throw InputError(folder.string(), "",
                     fmt::format("holds an unfinished result of {} ({}): choose another output folder", unfinished_by,
                                 kUnfinishedMarker));
  inspection.unfinished = unfinished_by == options.command;
  if (!contents.result.empty() && !options.overwrite && !inspection.unfinished)
    throw InputError(folder.string(), "",
                     fmt::format("holds an earlier result of {} ({}): pass --overwrite to replace it, or choose "
                                 "another output folder",
                                 options.command, Describe(contents)));
  return inspection;
}

// --overwrite keeps the earlier result until the new one is finished: its files are moved into
// this hidden subfolder (kMovedMarker inside once all are), restored by the next run when the new
// result stays unfinished, and removed by FinishOutputFolder. A kill thus leaves the old result
// (here, restored by the next run) or the new one.
constexpr const char* kPreviousFolder = ".vbc-previous";
constexpr const char* kMovedMarker = ".moved";

// Renames `from` to `to` (creating its folder); InputError naming both when that fails.
void Move(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_directories(to.parent_path(), ec);
  fs::rename(from, to, ec);
  if (ec) throw InputError(from.string(), "", fmt::format("cannot move it to {}: {}", to.string(), ec.message()));
}

// Moves the earlier result's files into kPreviousFolder (after the folder is marked unfinished).
void MoveAside(const fs::path& folder, const std::vector<fs::path>& result) {
  const fs::path previous = folder / kPreviousFolder;
  std::error_code ec;
  fs::remove_all(previous, ec);
  for (const fs::path& file : result) Move(file, previous / file.lexically_relative(folder));
  WriteBytesAtomically(previous / kMovedMarker, "");
}

// What a killed --overwrite run left in kPreviousFolder, put right: the earlier result back in
// place of an unfinished new one (or of a move that was interrupted), or, when the new one was
// finished, the folder removed.
void RestorePrevious(const OutputFolderOptions& options, const fs::path& folder) {
  const fs::path previous = folder / kPreviousFolder;
  std::error_code ec;
  if (!fs::is_directory(previous, ec)) return;
  const bool moved = fs::exists(previous / kMovedMarker, ec);
  const bool unfinished = fs::exists(folder / kUnfinishedMarker, ec);
  if (moved && !unfinished) {
    fs::remove_all(previous, ec);
    return;
  }
  if (moved) {  // the unfinished new result and its temporaries
    const FolderContents contents = ListContents(options, folder);
    for (const fs::path& file : contents.result) Remove(file);
    for (const fs::path& file : contents.temporaries) fs::remove(file, ec);
  }
  fs::remove(previous / kMovedMarker, ec);
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(previous, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec))
    if (it->is_regular_file()) files.push_back(it->path());
  for (const fs::path& file : files) Move(file, folder / file.lexically_relative(previous));
  fs::remove_all(previous, ec);
  fs::remove(folder / kUnfinishedMarker, ec);
  VBC_LOG_INFO("{}: restored the earlier result an interrupted --overwrite run was replacing ({} files)",
               folder.string(), files.size());
}

}  // namespace

void CheckOutputFolder(const OutputFolderOptions& options, const fs::path& folder) { Inspect(options, folder); }

OutputFolderSummary PrepareOutputFolder(const OutputFolderOptions& options, const fs::path& folder) {
  if (!folder.empty()) CheckOutsideInputs(folder, options.inputs);  // before RestorePrevious changes anything
  RestorePrevious(options, folder);
  const Inspection inspection = Inspect(options, folder);
  OutputFolderSummary summary;
  if (!inspection.exists) CreateFolder(folder);
  // Marked unfinished before anything is moved or removed: a kill from here on leaves a folder
  // that readers refuse and the next run of the command puts right (RestorePrevious) or replaces.
  WriteBytesAtomically(folder / kUnfinishedMarker, options.command + "\n");
  // A finished earlier result is kept aside until the new one is finished; an unfinished one goes.
  if (inspection.unfinished) {
    for (const fs::path& file : inspection.contents.result) Remove(file);
  } else if (!inspection.contents.result.empty()) {
    MoveAside(folder, inspection.contents.result);
  }
  summary.removed_files = static_cast<int>(inspection.contents.result.size());
  for (const fs::path& file : inspection.contents.temporaries) {
    std::error_code ec;
    summary.removed_temporaries += fs::remove(file, ec) ? 1 : 0;
  }
  if (summary.removed_files > 0)
    VBC_LOG_INFO("{}: {} ({} files)", folder.string(),
                 inspection.unfinished ? "removed the unfinished earlier result"
                                       : "moved the earlier result aside until the new one is finished",
                 summary.removed_files);
  if (summary.removed_temporaries > 0)
    VBC_LOG_INFO("{}: removed {} temporary files of an interrupted run", folder.string(), summary.removed_temporaries);
  return summary;
}

void FinishOutputFolder(const fs::path& folder) {
  std::error_code ec;
  fs::remove(folder / kUnfinishedMarker, ec);
  if (ec) throw InputError((folder / kUnfinishedMarker).string(), "", "cannot remove: " + ec.message());
  fs::remove_all(folder / kPreviousFolder, ec);  // the result the new one replaced
}

void CheckCompleteResult(const fs::path& folder, int num_frames) {
  const std::string unfinished_by = UnfinishedBy(folder);
  if (!unfinished_by.empty())
    throw InputError(folder.string(), "",
                     fmt::format("an unfinished result of {} (its run was interrupted, or is still running): rerun it",
                                 unfinished_by));
  const std::string written_by = ResultWrittenBy(folder);
  if (written_by != "vbc synth" && written_by != "vbc studio render") return;
  const Json summary = ReadJsonFile(folder / kSummaryFile);
  if (!summary.contains("frames") || !summary["frames"].is_number_integer()) return;
  const int64_t listed = summary["frames"].get<int64_t>();
  if (listed != num_frames)
    throw InputError(folder.string(), "",
                     fmt::format("holds {} frames but its summary.json ({}) lists {}: frames of two runs are mixed; "
                                 "rerun {} with --overwrite",
                                 num_frames, written_by, listed, written_by));
}

}  // namespace vbc
