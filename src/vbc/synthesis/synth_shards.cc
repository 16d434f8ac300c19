#include "vbc/synthesis/synth_shards.h"

#include <fmt/format.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>

#include "vbc/database/image_store.h"
#include "vbc/synthesis/synth_summary.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/output_folder.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

constexpr const char* kSynthCommand = "vbc synth";

// The block folders under OUT/shards, by index; InputError unless they are all N of one run.
std::vector<fs::path> BlockFolders(const fs::path& output) {
  const fs::path shards = output / kShardsFolderName;
  std::map<int, std::map<int, fs::path>> by_count;
  const std::regex pattern("frames-([0-9]+)-of-([0-9]+)");
  if (fs::is_directory(shards)) {
    for (const auto& entry : fs::directory_iterator(shards)) {
      std::smatch m;
      const std::string name = entry.path().filename().string();
      if (entry.is_directory() && std::regex_match(name, m, pattern)) by_count[std::stoi(m[2])][std::stoi(m[1])] = entry.path();
    }
  }
  if (by_count.empty())
    throw InputError(output.string(), "", "no frame ranges to assemble (no shards/frames-I-of-N: run vbc synth --shard I/N)");
  if (by_count.size() > 1)
    throw InputError(shards.string(), "", "holds frame ranges of runs with different N: remove all but one run's");
  const auto& [count, blocks] = *by_count.begin();
  std::vector<fs::path> folders;
  for (int i = 0; i < count; ++i) {
    const fs::path block = SynthShardFolder(output, {i, count});
    if (!blocks.count(i))
      throw InputError(block.string(), "", fmt::format("frame range {}/{} is missing: run it (vbc synth --shard {}/{})", i, count, i, count));
    folders.push_back(block);
  }
  return folders;
}

// A block's summary.json, checked complete and of the same run as `first` (null for block 0).
Json ReadBlock(const fs::path& block, int index, int count, const Json& first) {
  if (ResultWrittenBy(block) != kSynthCommand || fs::exists(block / kUnfinishedMarker) ||
      !fs::exists(block / kFrameStatsFileName))
    throw InputError(block.string(), "", fmt::format("frame range {}/{} is incomplete (killed or still running): rerun "
                                                     "it (vbc synth --shard {}/{})", index, count, index, count));
  const Json summary = ReadJsonFile(block / "summary.json");
  const std::string source = (block / "summary.json").string();
  const Json& shard = summary.value("shard", Json());
  if (!shard.is_object() || shard.value("index", -1) != index || shard.value("count", -1) != count)
    throw InputError(source, "shard", fmt::format("not frame range {}/{}", index, count));
  if (!first.is_null()) {
    for (const char* key : {"plan", "database", "mode", "options", "frame_range"}) {
      if (summary.value(key, Json()) != first.value(key, Json()))
        throw InputError(source, key, fmt::format("differs from frame range 0/{}'s: the ranges are of different runs; "
                                                  "rerun this one", count));
    }
    if (shard.value("all_frames", Json()) != first["shard"].value("all_frames", Json()))
      throw InputError(source, "shard.all_frames", "differs from frame range 0's");
  }
  CheckCompleteResult(block, static_cast<int>(shard.value("frames", Json::array()).size()));
  return summary;
}

// summary.json of the whole run from the blocks' summaries and per-frame statistics.
Json AssembledSummary(const std::vector<Json>& blocks, const std::vector<FrameSynthStats>& stats) {
  Json summary = blocks.front();
  summary.erase("shard");
  double frame_ms = 0, setup_ms = 0;
  int64_t loaded = 0, reused = 0;
  double cached_mb = 0;
  for (const Json& b : blocks) {
    frame_ms += b.value("ms_per_frame", 0.0) * b.value("frames", 0);
    setup_ms = std::max(setup_ms, b.value("setup_ms", 0.0));
    loaded += b["source_views"].value("loaded", int64_t{0});
    reused += b["source_views"].value("reused", int64_t{0});
    cached_mb = std::max(cached_mb, b["source_views"].value("cached_mb", 0.0));
  }
  summary.update(SummarizeFrameStats(stats));
  summary["frames"] = stats.size();
  summary["ms_per_frame"] = frame_ms / std::max<size_t>(1, stats.size());
  summary["setup_ms"] = setup_ms;
  summary["source_views"] = {{"loaded", loaded}, {"reused", reused}, {"cached_mb", cached_mb}};
  summary["assembled_from"] = blocks.size();
  return summary;
}

}  // namespace

fs::path SynthShardFolder(const fs::path& output, const ShardSpec& spec) {
  return output / kShardsFolderName / fmt::format("frames-{}-of-{}", spec.index, spec.count);
}

std::vector<int> FrameBlock(const std::vector<int>& frames, const ShardSpec& spec) {
  const size_t n = frames.size();
  const size_t from = n * spec.index / spec.count, to = n * (spec.index + 1) / spec.count;
  return std::vector<int>(frames.begin() + from, frames.begin() + to);
}

Json AssembleSynth(const AssembleOptions& options) {
  const std::vector<fs::path> folders = BlockFolders(options.output);
  const int count = static_cast<int>(folders.size());
  std::vector<Json> blocks;
  for (int i = 0; i < count; ++i) blocks.push_back(ReadBlock(folders[i], i, count, i ? blocks.front() : Json()));

  OutputFolderOptions output_folder;
  output_folder.command = kSynthCommand;
  output_folder.subfolders = {"debug"};
  output_folder.overwrite = options.overwrite;
  PrepareOutputFolder(output_folder, options.output);
  std::vector<FrameSynthStats> stats;
  std::vector<cv::Mat> video;
  for (int i = 0; i < count; ++i) {
    const fs::path stats_file = folders[i] / kFrameStatsFileName;
    const Json per_frame = ReadJsonFile(stats_file);
    const std::vector<int> frames = blocks[i]["shard"]["frames"].get<std::vector<int>>();
    if (!per_frame.is_array() || per_frame.size() != frames.size())
      throw InputError(stats_file.string(), "", fmt::format("expected {} frames' statistics", frames.size()));
    for (size_t k = 0; k < frames.size(); ++k) {
      const std::string name = fmt::format("frame_{:06d}.png", frames[k]);
      LinkOrCopyAtomically(folders[i] / name, options.output / name);
      for (const char* layer : {"sources", "holes", "ignored"}) {
        const fs::path debug = folders[i] / "debug" / fmt::format("{}_{:06d}.png", layer, frames[k]);
        if (fs::exists(debug)) LinkOrCopyAtomically(debug, options.output / "debug" / debug.filename());
      }
      stats.push_back(FrameStatsFromJson(per_frame[k], stats_file.string()));
      if (!options.write_video) continue;
      const cv::Mat bgra = cv::imread((options.output / name).string(), cv::IMREAD_UNCHANGED);
      if (bgra.empty() || bgra.channels() != 4) throw InputError((folders[i] / name).string(), "", "not an RGBA PNG");
      cv::Mat bgr;
      cv::cvtColor(bgra, bgr, cv::COLOR_BGRA2BGR);  // the composite a single run encodes
      video.push_back(bgr);
    }
  }
  if (options.write_video) WriteMp4Atomically(options.output / "video.mp4", video, blocks.front()["shard"]["fps"].get<double>());
  const Json summary = AssembledSummary(blocks, stats);
  WriteJsonFile(options.output / "summary.json", summary);
  FinishOutputFolder(options.output);
  if (!options.keep_shards) fs::remove_all(options.output / kShardsFolderName);
  return summary;
}

}  // namespace vbc
