// The `vbc` binary end to end: help texts, actor/motion/preview/camera commands on real files,
// retrieval (`vbc retrieve`, `vbc plan show`) on a tiny capture, and bad inputs (exit code 2 and a
// message naming the file).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kSampleMesh = "/usr/share/assimp/models/Collada/human.zae";
const fs::path kBoxing = "/usr/share/assimp/models/BVH/Boxing_Toes.bvh";

fs::path SharedActor() { return testing::SharedDataDir() / "actors/mh-male-casual/actor.glb"; }

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string Quote(const std::string& s) { return "'" + s + "'"; }

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs `vbc --log-level <log_level> <args>` (args already shell-quoted where needed), capturing
// stdout and stderr; in the folder `cwd` when one is given.
CommandResult Vbc(const std::string& args, const std::string& log_level = "warn", const fs::path& cwd = {}) {
  static int counter = 0;
  const fs::path dir = testing::TempDir("cli_runs");
  const fs::path out = dir / ("out" + std::to_string(counter) + ".txt");
  const fs::path err = dir / ("err" + std::to_string(counter++) + ".txt");
  const std::string command = (cwd.empty() ? "" : "cd " + Quote(cwd.string()) + " && ") + Quote(VBC_EXE) +
                              " --log-level " + log_level + " " + args + " >" + Quote(out.string()) + " 2>" +
                              Quote(err.string());
  const int status = std::system(command.c_str());
  CommandResult run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = ReadText(out);
  run.err = ReadText(err);
  return run;
}

// Exit code 2 and an error message that names `file`.
void ExpectInputError(const CommandResult& run, const std::string& file) {
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find(file), std::string::npos) << "message does not name " << file << ": " << run.err;
}

// A whole PNG file: signature, IHDR first, every chunk complete with a correct CRC, IDAT data, IEND
// last. Returns the IHDR size.
bool PngSize(const fs::path& path, int* width, int* height) {
  const std::string s = ReadText(path);
  if (s.size() < 24 || s.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || s.compare(12, 4, "IHDR") != 0) return false;
  auto be32 = [&](size_t at) {
    return (uint32_t{static_cast<uint8_t>(s[at])} << 24) | (uint32_t{static_cast<uint8_t>(s[at + 1])} << 16) |
           (uint32_t{static_cast<uint8_t>(s[at + 2])} << 8) | uint32_t{static_cast<uint8_t>(s[at + 3])};
  };
  auto crc32 = [&](size_t begin, size_t end) {  // zlib's CRC-32, bitwise
    uint32_t crc = 0xffffffffu;
    for (size_t i = begin; i < end; ++i) {
      crc ^= static_cast<uint8_t>(s[i]);
      for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    return ~crc;
  };
  bool idat = false;
  for (size_t at = 8; at + 12 <= s.size();) {
    const size_t length = be32(at);
    if (at + 12 + length > s.size() || crc32(at + 4, at + 8 + length) != be32(at + 8 + length)) return false;
    const std::string type = s.substr(at + 4, 4);
    idat = idat || type == "IDAT";
    at += 12 + length;
    if (type == "IEND") {
      *width = static_cast<int>(be32(16));
      *height = static_cast<int>(be32(20));
      return idat && at == s.size();
    }
  }
  return false;
}

size_t CountLines(const std::string& text) { return static_cast<size_t>(std::count(text.begin(), text.end(), '\n')); }

TEST(Cli, HelpListsCommandsAndOptions) {
  const CommandResult top = Vbc("--help");
  EXPECT_EQ(top.exit_code, 0) << top.err;
  for (const char* word : {"actor", "motion", "preview", "camera", "retrieve", "plan", "--threads"}) {
    EXPECT_NE(top.out.find(word), std::string::npos) << word;
  }
  const std::vector<std::pair<std::string, std::vector<std::string>>> commands = {
      {"actor build", {"--sample", "--mesh", "--joints", "--output"}},
      {"actor import", {"--unit-scale", "--output"}},
      {"actor info", {"--json"}},
      {"motion info", {"--json"}},
      {"motion retarget", {"--actor", "--motion", "--joint-map", "--fps", "--frames", "--output"}},
      {"preview", {"--actor", "--motion", "--camera", "--view", "--shading", "--cell", "--output"}},
      {"camera path", {"--preset", "--radius", "--output"}},
      {"camera convert", {"--output"}},
      {"camera info", {"--json"}},
      {"retrieve",
       {"--db", "--query", "--actor", "--candidates", "--lambda", "--min-length", "--alpha-rank", "--theta-vis",
        "--transition-window", "--timeline", "--output"}},
      {"plan show", {"--frames", "--json", "--output"}}};
  for (const auto& [command, options] : commands) {
    const CommandResult run = Vbc(command + " --help");
    EXPECT_EQ(run.exit_code, 0) << command << ": " << run.err;
    for (const std::string& option : options) {
      EXPECT_NE(run.out.find(option), std::string::npos) << command << " --help lacks " << option;
    }
  }
}

// The sample actor is written once for the suite (bone heat takes a couple of seconds).
class CliWithSampleActor : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::TempDir("cli");
    if (!fs::exists(kSampleMesh)) return;
    if (build_.exit_code == 0 && fs::exists(ActorPath())) return;  // built by an earlier suite
    fs::remove(ActorPath());
    build_ = Vbc("actor build --sample -o " + Quote(ActorPath().string()));
  }
  void SetUp() override {
    VBC_REQUIRE_FILE(kSampleMesh);
    ASSERT_EQ(build_.exit_code, 0) << build_.err;
    ASSERT_TRUE(fs::exists(ActorPath()));
  }
  static fs::path ActorPath() { return dir_ / "sample.glb"; }
  static fs::path dir_;
  static CommandResult build_;
};

fs::path CliWithSampleActor::dir_;
CommandResult CliWithSampleActor::build_;

TEST_F(CliWithSampleActor, ActorInfoJson) {
  const CommandResult run = Vbc("actor info " + Quote(ActorPath().string()) + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json j = json::parse(run.out);
  EXPECT_GE(j.at("vertices").get<int>(), 5000);
  EXPECT_GT(j.at("faces").get<int>(), 5000);
  EXPECT_EQ(j.at("joints").get<int>(), 23);
  EXPECT_EQ(j.at("canonical_joints").size(), 16u);
  EXPECT_EQ(j.at("body_parts").get<int>(), 16);
  EXPECT_EQ(j.at("unlabelled_vertices").get<int>(), 0);
  EXPECT_LE(j.at("max_weight_sum_error").get<double>(), 1e-5);
  EXPECT_GE(j.at("textures").size(), 1u);
}

TEST(Cli, SharedActorInfoJson) {
  VBC_REQUIRE_FILE(SharedActor());
  const CommandResult run = Vbc("actor info " + Quote(SharedActor().string()) + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json j = json::parse(run.out);
  EXPECT_EQ(j.at("joints").get<int>(), 31);
  EXPECT_EQ(j.at("canonical_joints").size(), 16u);
  EXPECT_EQ(j.at("unlabelled_vertices").get<int>(), 0);
}

TEST(Cli, MotionInfoJson) {
  VBC_REQUIRE_FILE(kBoxing);
  const CommandResult run = Vbc("motion info " + Quote(kBoxing.string()) + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json j = json::parse(run.out);
  EXPECT_EQ(j.at("format").get<std::string>(), "bvh");
  EXPECT_EQ(j.at("frames").get<int>(), 3069);        // "Frames: 3069"
  EXPECT_NEAR(j.at("fps").get<double>(), 100, 1e-6);  // "Frame Time: 0.010000"
  EXPECT_GT(j.at("joints").size(), 15u);
}

TEST_F(CliWithSampleActor, RetargetWritesBvhOnTheActorSkeleton) {
  VBC_REQUIRE_FILE(kBoxing);
  const fs::path out = dir_ / "boxing_on_sample.bvh";
  const CommandResult run = Vbc("motion retarget --actor " + Quote(ActorPath().string()) + " --motion " + Quote(kBoxing.string()) +
                      " --frames 0:600 -o " + Quote(out.string()));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const CommandResult info = Vbc("motion info " + Quote(out.string()) + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const json j = json::parse(info.out);
  EXPECT_EQ(j.at("joints").size(), 23u);  // the sample actor's skeleton
  EXPECT_EQ(j.at("frames").get<int>(), 600);
  EXPECT_NEAR(j.at("fps").get<double>(), 100, 1e-3);
}

TEST_F(CliWithSampleActor, PreviewWithTrackingViewAndCameraPath) {
  VBC_REQUIRE_FILE(kBoxing);
  const fs::path sheet = dir_ / "sheet.png";
  fs::remove(sheet);
  const std::string common = "preview --actor " + Quote(ActorPath().string()) + " --motion " + Quote(kBoxing.string()) +
                             " --frames 0:300:100 --cell 64 --columns 3";
  const CommandResult run = Vbc(common + " -o " + Quote(sheet.string()));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  int width = 0, height = 0;
  ASSERT_TRUE(PngSize(sheet, &width, &height)) << sheet;
  EXPECT_EQ(width, 3 * 64);
  EXPECT_EQ(height, static_cast<int>(1.4 * 64));

  const fs::path path = dir_ / "orbit.json";
  const CommandResult path_run = Vbc("camera path --preset orbit -o " + Quote(path.string()));
  ASSERT_EQ(path_run.exit_code, 0) << path_run.err;
  EXPECT_NO_THROW(json::parse(ReadText(path)));
  const fs::path orbit_sheet = dir_ / "orbit_sheet.png";
  const CommandResult orbit = Vbc(common + " --camera " + Quote(path.string()) + " -o " + Quote(orbit_sheet.string()));
  ASSERT_EQ(orbit.exit_code, 0) << orbit.err;
  ASSERT_TRUE(PngSize(orbit_sheet, &width, &height)) << orbit_sheet;
  EXPECT_EQ(width, 3 * 64);
}

// ---- Retrieval on a tiny capture.

// cameras.json: `count` level cameras of 160x120 (45 degrees vertical field of view) on a circle of
// 3.5 m at 1 m height, all looking at the vertical axis through the origin.
void WriteTinyRig(const fs::path& path, int count) {
  json cameras = json::array();
  const double f = 60 / std::tan(22.5 * M_PI / 180);
  for (int c = 0; c < count; ++c) {
    // Centre (3.5 sin a, 1, 3.5 cos a), looking along -(sin a, 0, cos a) with +Y up.
    const double a = 2 * M_PI * c / count, ca = std::cos(a), sa = std::sin(a);
    cameras.push_back({{"name", "c" + std::to_string(c)}, {"width", 160}, {"height", 120}, {"fx", f}, {"fy", f},
                       {"cx", 79.5}, {"cy", 59.5}, {"R", {ca, 0, -sa, 0, -1, 0, -sa, 0, -ca}}, {"t", {0, 1.0, 3.5}}});
  }
  WriteText(path, json{{"cameras", cameras}}.dump(1));
}

// A tiny database (3 cameras, the builtin walk and punch, 15 frames each; ~1.5 s) and a 30-frame
// query of Boxing_Toes.bvh, made once for the suite on the sample actor.
class CliWithCapture : public CliWithSampleActor {
 protected:
  static void SetUpTestSuite() {
    CliWithSampleActor::SetUpTestSuite();
    if (build_.exit_code != 0 || !fs::exists(kBoxing)) return;
    const std::string actor = Quote(ActorPath().string());
    WriteTinyRig(dir_ / "rig.json", 3);
    fs::remove_all(DbPath());
    capture_ = Vbc("studio capture --actor " + actor + " --rig " + Quote((dir_ / "rig.json").string()) +
                   " --motion builtin:walk --motion builtin:punch --frames 15 --fps 30 -o " + Quote(DbPath().string()));
    query_ = Vbc("query create --actor " + actor + " --motion " + Quote(kBoxing.string()) +
                 " --frames 0:30 --size 160x120 -o " + Quote(QueryPath().string()));
  }
  void SetUp() override {
    CliWithSampleActor::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    VBC_REQUIRE_FILE(kBoxing);
    ASSERT_EQ(capture_.exit_code, 0) << capture_.err;
    ASSERT_EQ(query_.exit_code, 0) << query_.err;
  }
  static fs::path DbPath() { return dir_ / "db"; }
  static fs::path QueryPath() { return dir_ / "query.json"; }
  // A plan of the query and its ground truth (frames 0-3, no video), made on first use.
  static fs::path SynthPlan() {
    const fs::path plan = dir_ / "synth_plan.json";
    if (!fs::exists(plan)) {
      const CommandResult run = Vbc("retrieve --db " + Quote(DbPath().string()) + " --query " +
                                    Quote(QueryPath().string()) + " -o " + Quote(plan.string()));
      EXPECT_EQ(run.exit_code, 0) << run.err;
    }
    return plan;
  }
  static fs::path Truth() {
    const fs::path truth = dir_ / "synth_truth";
    if (!fs::exists(truth / "summary.json")) {
      fs::remove_all(truth);
      const CommandResult run = Vbc("studio render --actor " + Quote(ActorPath().string()) + " --query " +
                                    Quote(QueryPath().string()) + " --frames 0:4 --no-video -o " +
                                    Quote(truth.string()));
      EXPECT_EQ(run.exit_code, 0) << run.err;
    }
    return truth;
  }
  static CommandResult capture_, query_;
};

CommandResult CliWithCapture::capture_;
CommandResult CliWithCapture::query_;

TEST_F(CliWithCapture, RetrieveWritesPlanAndTimelineThatPlanShowReads) {
  const fs::path plan = dir_ / "plan.json", timeline = dir_ / "plan.png", shown = dir_ / "shown.png";
  for (const fs::path& p : {plan, timeline, shown}) fs::remove(p);
  // The database's own actor.glb is the actor (no --actor).
  const CommandResult run = Vbc("retrieve --db " + Quote(DbPath().string()) + " --query " + Quote(QueryPath().string()) +
                                " -o " + Quote(plan.string()) + " --timeline " + Quote(timeline.string()));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("Retrieval plan"), std::string::npos) << run.out;
  const json j = json::parse(ReadText(plan));
  EXPECT_EQ(j.at("format").get<std::string>(), "vbc-plan");
  EXPECT_EQ(fs::path(j.at("actor").get<std::string>()).filename(), "actor.glb");
  const json& summary = j.at("summary");
  EXPECT_EQ(summary.at("frames").get<int>(), 30);
  EXPECT_EQ(summary.at("seq_to_seq_frames").get<int>() + summary.at("frame_to_seq_frames").get<int>(), 30);
  EXPECT_EQ(summary.at("database_frames").get<int>(), 30);
  EXPECT_EQ(summary.at("database_frame_views").get<int>(), 90);
  EXPECT_EQ(j.at("frames").size(), 30u);
  int width = 0, height = 0;
  EXPECT_TRUE(PngSize(timeline, &width, &height)) << timeline;
  EXPECT_GT(width, 0);
  EXPECT_GT(height, 0);

  const std::string plan_arg = Quote(plan.string());
  const CommandResult show = Vbc("plan show " + plan_arg);
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_NE(show.out.find("Retrieval plan"), std::string::npos) << show.out;
  const CommandResult frames = Vbc("plan show " + plan_arg + " --frames");
  ASSERT_EQ(frames.exit_code, 0) << frames.err;
  EXPECT_EQ(frames.out.compare(0, show.out.size(), show.out), 0) << "--frames only appends";
  EXPECT_GE(CountLines(frames.out), CountLines(show.out) + 30) << frames.out;
  const CommandResult summary_json = Vbc("plan show " + plan_arg + " --json");
  ASSERT_EQ(summary_json.exit_code, 0) << summary_json.err;
  EXPECT_EQ(json::parse(summary_json.out).at("frames").get<int>(), 30);
  const CommandResult draw = Vbc("plan show " + plan_arg + " -o " + Quote(shown.string()));
  ASSERT_EQ(draw.exit_code, 0) << draw.err;
  int shown_width = 0, shown_height = 0;
  EXPECT_TRUE(PngSize(shown, &shown_width, &shown_height)) << shown;
  EXPECT_EQ(shown_width, width);
  EXPECT_EQ(shown_height, height);
}

// Log lines go to stderr: what a command prints on stdout (here: nothing; elsewhere `--json`)
// stays parseable when the log level lets info lines through.
TEST_F(CliWithCapture, InfoLogLinesGoToStderrNotStdout) {
  const fs::path poses = dir_ / "true_poses.json";
  const CommandResult run = Vbc("db poses " + Quote(DbPath().string()) + " --which true -o " + Quote(poses.string()), "info");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, "");
  EXPECT_NE(run.err.find("info wrote"), std::string::npos) << run.err;
  const CommandResult info = Vbc("db info " + Quote(DbPath().string()) + " --json", "info");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NO_THROW((void)json::parse(info.out)) << info.out;
}

TEST_F(CliWithCapture, RetrieveOnFolderWithoutCatalog) {
  const fs::path empty = testing::TempDir("cli_bad") / "no_catalog";
  fs::remove_all(empty);
  fs::create_directories(empty);
  const fs::path plan = dir_ / "never_plan.json";
  const CommandResult run = Vbc("retrieve --db " + Quote(empty.string()) + " --query " + Quote(QueryPath().string()) +
                                " -o " + Quote(plan.string()));
  ExpectInputError(run, empty.string());
  EXPECT_NE(run.err.find("catalog"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(plan));
  EXPECT_TRUE(fs::is_empty(empty)) << "retrieval must not create a database";
}

// fps 1e6 made `vbc retrieve` grow without bound, and a 100000x100000 query failed only at
// allocation after `studio render` had made its output folder (issue 26): both are refused before
// anything is written.
TEST_F(CliWithCapture, QueryOutsideTheLimitsIsRefusedBeforeAnyOutput) {
  const fs::path dir = dir_ / "limits";
  fs::remove_all(dir);
  fs::create_directories(dir);
  json fast = json::parse(ReadText(QueryPath()));
  fast["fps"] = 1e6;
  WriteText(dir / "fast.json", fast.dump(1));
  const CommandResult retrieve = Vbc("retrieve --db " + Quote(DbPath().string()) + " --query " +
                                     Quote((dir / "fast.json").string()) + " -o " + Quote((dir / "plan.json").string()));
  ExpectInputError(retrieve, (dir / "fast.json").string());
  EXPECT_NE(retrieve.err.find("field 'fps'"), std::string::npos) << retrieve.err;
  EXPECT_FALSE(fs::exists(dir / "plan.json"));
  json big = json::parse(ReadText(QueryPath()));
  big["width"] = 100000;
  big["height"] = 100000;
  WriteText(dir / "big.json", big.dump(1));
  const CommandResult render = Vbc("studio render --actor " + Quote(ActorPath().string()) + " --query " +
                                   Quote((dir / "big.json").string()) + " -o " + Quote((dir / "gt").string()));
  ExpectInputError(render, (dir / "big.json").string());
  EXPECT_FALSE(fs::exists(dir / "gt"));
}

// A hand-written query with a motion file relative to the query's folder renders from anywhere,
// as retrieval reads it.
TEST_F(CliWithCapture, StudioRenderResolvesTheQuerysRelativePaths) {
  const fs::path hand = dir_ / "hand_query";
  fs::remove_all(hand);
  fs::create_directories(hand);
  fs::copy_file(kBoxing, hand / "motion.bvh");
  json q = json::parse(ReadText(QueryPath()));
  q["motion"]["file"] = "motion.bvh";
  WriteText(hand / "query.json", q.dump(1));
  ASSERT_NE(fs::current_path(), hand);
  const CommandResult render = Vbc("studio render --actor " + Quote(ActorPath().string()) + " --query " +
                                   Quote((hand / "query.json").string()) + " --frames 0:2 --no-video -o " +
                                   Quote((hand / "gt").string()));
  ASSERT_EQ(render.exit_code, 0) << render.err;
  EXPECT_TRUE(fs::exists(hand / "gt" / "frame_000001.png"));
  EXPECT_FALSE(fs::exists(hand / "gt" / "video.mp4"));
  const CommandResult retrieve = Vbc("retrieve --db " + Quote(DbPath().string()) + " --query " +
                                     Quote((hand / "query.json").string()) + " -o " + Quote((hand / "plan.json").string()));
  EXPECT_EQ(retrieve.exit_code, 0) << retrieve.err;
}

// ---- Output folders and paths (issue 26).

std::vector<std::string> FolderListing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    names.push_back(fs::relative(entry.path(), dir).string());
  std::sort(names.begin(), names.end());
  return names;
}

// `vbc synth` into a folder holding an earlier, longer result left the old frames (and with
// --no-video the old video.mp4) beside the new summary.json, and `vbc eval` scored the mix; the
// hidden temporaries of a killed run were counted as frames.
TEST_F(CliWithCapture, SynthRerunIsRefusedOrReplacesTheWholeResult) {
  const fs::path dir = dir_ / "rerun", out = dir / "out", truth = dir / "truth";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string synth = "synth --plan " + Quote(SynthPlan().string()) + " -o " + Quote(out.string());
  ASSERT_EQ(Vbc(synth + " --frames 0:6").exit_code, 0);
  ASSERT_TRUE(fs::exists(out / "video.mp4"));
  const CommandResult refused = Vbc(synth + " --frames 0:4");
  ExpectInputError(refused, out.string());
  EXPECT_NE(refused.err.find("--overwrite"), std::string::npos) << refused.err;
  EXPECT_TRUE(fs::exists(out / "frame_000005.png"));
  const CommandResult replaced = Vbc(synth + " --frames 0:4 --no-video --overwrite");
  ASSERT_EQ(replaced.exit_code, 0) << replaced.err;
  EXPECT_EQ(FolderListing(out), (std::vector<std::string>{"frame_000000.png", "frame_000001.png", "frame_000002.png",
                                                          "frame_000003.png", "summary.json"}));
  EXPECT_EQ(json::parse(ReadText(out / "summary.json")).at("written_by"), "vbc synth");

  // What a SIGKILL leaves of the atomic writer: hidden temporaries, which are not frames.
  fs::copy(Truth(), truth, fs::copy_options::recursive);
  for (const fs::path& folder : {out, truth, truth / "masks"})
    fs::copy_file(out / "frame_000000.png", folder / ".frame_000005.tmp28308-10.png");
  const std::string eval = "eval --result " + Quote(out.string()) + " --truth " + Quote(truth.string()) + " -o ";
  const CommandResult scored = Vbc(eval + Quote((dir / "eval").string()));
  ASSERT_EQ(scored.exit_code, 0) << scored.err;
  EXPECT_EQ(json::parse(ReadText(dir / "eval" / "summary.json")).at("frames"), 4);
  // Frames of two runs: refused, naming the folder.
  fs::copy_file(out / "frame_000000.png", out / "frame_000009.png");
  const CommandResult mixed = Vbc(eval + Quote((dir / "eval2").string()));
  ExpectInputError(mixed, out.string());
  EXPECT_NE(mixed.err.find("mixed"), std::string::npos) << mixed.err;
}

// `vbc synth --options FILE`: the tuning knobs from a file, part of one or a result's
// summary.json, whose effective options give the same frames again.
TEST_F(CliWithCapture, SynthOptionsFileGivesTheKnobsAndASummaryGivesThemBack) {
  const fs::path dir = dir_ / "options";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string synth = "synth --plan " + Quote(SynthPlan().string()) + " --frames 0:3 --no-video -o ";
  std::ofstream(dir / "knobs.json") << R"({"temporal_filter": {"radius": 1}, "warp": {"surface_px": 6}})";
  const CommandResult first = Vbc(synth + Quote((dir / "a").string()) + " --options " + Quote((dir / "knobs.json").string()));
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const json options = json::parse(ReadText(dir / "a" / "summary.json")).at("options");
  EXPECT_EQ(options["temporal_filter"]["radius"], 1);
  EXPECT_EQ(options["warp"]["surface_px"], 6);
  EXPECT_TRUE(options["warp"].contains("constraints_per_part"));  // the rest at their defaults

  const CommandResult again = Vbc(synth + Quote((dir / "b").string()) + " --options " + Quote((dir / "a" / "summary.json").string()));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(json::parse(ReadText(dir / "b" / "summary.json")).at("options"), options);
  for (int f = 0; f < 3; ++f) {
    const std::string frame = "frame_00000" + std::to_string(f) + ".png";
    EXPECT_EQ(ReadText(dir / "a" / frame), ReadText(dir / "b" / frame)) << frame;
  }
  // A misspelt knob is refused before any output, naming the file and the key.
  std::ofstream(dir / "typo.json") << R"({"temporal_filter": {"raduis": 1}})";
  const CommandResult typo = Vbc(synth + Quote((dir / "c").string()) + " --options " + Quote((dir / "typo.json").string()));
  ExpectInputError(typo, (dir / "typo.json").string());
  EXPECT_NE(typo.err.find("temporal_filter.raduis"), std::string::npos) << typo.err;
  EXPECT_FALSE(fs::exists(dir / "c"));
}

// `vbc synth -o GT` replaced the ground-truth frames it would be compared with, `-o GT/backdrop`
// the plates it read; no command writes into a folder it reads.
TEST_F(CliWithCapture, CommandsNeverWriteIntoWhatTheyRead) {
  const fs::path dir = dir_ / "inputs", truth = dir / "truth";
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy(Truth(), truth, fs::copy_options::recursive);
  const std::vector<std::string> before = FolderListing(truth);
  const std::string frame = ReadText(truth / "frame_000000.png");
  const std::string plate = ReadText(truth / "backdrop" / "frame_000000.png");
  const std::string synth = "synth --plan " + Quote(SynthPlan().string()) + " --frames 0:2 --overwrite ";
  const CommandResult into_truth = Vbc(synth + "-o " + Quote(truth.string()));
  ExpectInputError(into_truth, truth.string());
  EXPECT_NE(into_truth.err.find("vbc studio render"), std::string::npos) << into_truth.err;
  const fs::path plates = truth / "backdrop";
  const CommandResult into_plates =
      Vbc(synth + "--background " + Quote(plates.string()) + " -o " + Quote(plates.string()));
  ExpectInputError(into_plates, plates.string());
  EXPECT_NE(into_plates.err.find("the input folder"), std::string::npos) << into_plates.err;
  const CommandResult into_db = Vbc(synth + "-o " + Quote((DbPath() / "out").string()));
  ExpectInputError(into_db, DbPath().string());
  EXPECT_FALSE(fs::exists(DbPath() / "out"));
  ExpectInputError(Vbc("db overlay " + Quote(DbPath().string()) + " -o " + Quote((DbPath() / "overlays").string())),
                   DbPath().string());
  ExpectInputError(Vbc("eval holdout --db " + Quote(DbPath().string()) + " --camera c0 -o " +
                       Quote((DbPath() / "holdout").string())),
                   DbPath().string());
  EXPECT_FALSE(fs::exists(DbPath() / "overlays"));
  EXPECT_FALSE(fs::exists(DbPath() / "holdout"));
  const CommandResult eval_into_truth = Vbc("eval --result " + Quote(truth.string()) + " --truth " +
                                            Quote(truth.string()) + " -o " + Quote((truth / "eval").string()));
  ExpectInputError(eval_into_truth, truth.string());
  // A ground truth rendered over a synth result, even with --overwrite.
  const fs::path result = dir / "result";
  fs::create_directories(result);
  fs::copy_file(truth / "frame_000000.png", result / "frame_000000.png");
  WriteText(result / "summary.json", R"({"written_by": "vbc synth", "frames": 1})");
  const CommandResult render_over_result = Vbc("studio render --actor " + Quote(ActorPath().string()) + " --query " +
                                               Quote(QueryPath().string()) + " --frames 0:2 --overwrite -o " +
                                               Quote(result.string()));
  ExpectInputError(render_over_result, result.string());
  EXPECT_NE(render_over_result.err.find("vbc synth"), std::string::npos) << render_over_result.err;
  EXPECT_FALSE(fs::exists(result / "masks"));
  EXPECT_EQ(FolderListing(truth), before);
  EXPECT_EQ(ReadText(truth / "frame_000000.png"), frame);
  EXPECT_EQ(ReadText(plates / "frame_000000.png"), plate);
}

// Relative database and query paths in a plan resolved against the working folder, and eval's
// summary.json stored relative result paths, so `vbc report` from another folder failed.
TEST_F(CliWithCapture, PathsInPlansAndEvalSummariesResolveAgainstTheirFile) {
  const fs::path dir = dir_ / "paths", moved = dir / "moved";
  fs::remove_all(dir);
  fs::create_directories(moved);
  json plan = json::parse(ReadText(SynthPlan()));
  plan["database"] = fs::relative(DbPath(), moved).string();
  plan["query"] = fs::relative(QueryPath(), moved).string();
  ASSERT_TRUE(fs::path(plan["database"].get<std::string>()).is_relative());
  WriteText(moved / "plan.json", plan.dump(1));
  ASSERT_NE(fs::current_path(), moved);
  const CommandResult synth = Vbc("synth --plan " + Quote((moved / "plan.json").string()) +
                                  " --frames 0:4 --no-video -o " + Quote((moved / "out").string()));
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  fs::copy(Truth(), dir / "truth", fs::copy_options::recursive);
  const CommandResult eval = Vbc("eval --result full=moved/out --truth truth -o eval", "warn", dir);
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  const json summary = json::parse(ReadText(dir / "eval" / "summary.json"));
  EXPECT_EQ(summary.at("modes").at("full").at("result"), (moved / "out").string());
  EXPECT_EQ(summary.at("truth"), (dir / "truth").string());
  const CommandResult report = Vbc("report --eval " + Quote((dir / "eval").string()) + " --truth " +
                                   Quote((dir / "truth").string()) + " -o " + Quote((dir / "report.html").string()));
  ASSERT_EQ(report.exit_code, 0) << report.err;
  EXPECT_TRUE(fs::exists(dir / "report.html"));
}

// ---- Bad inputs.

TEST(Cli, TruncatedBvh) {
  VBC_REQUIRE_FILE(kBoxing);
  const std::string text = ReadText(kBoxing);
  const fs::path bad = testing::TempDir("cli_bad") / "truncated.bvh";
  WriteText(bad, text.substr(0, text.find("MOTION") + 200));  // cut inside the first frame line
  ExpectInputError(Vbc("motion info " + Quote(bad.string())), bad.string());
}

TEST(Cli, BvhWithNan) {
  VBC_REQUIRE_FILE(kBoxing);
  std::string text = ReadText(kBoxing);
  // Replace the first value of the third frame by nan.
  size_t at = text.find("Frame Time");
  for (int line = 0; line < 3; ++line) at = text.find('\n', at) + 1;
  const size_t end = text.find_first_of(" \t", at);
  text.replace(at, end - at, "nan");
  const fs::path bad = testing::TempDir("cli_bad") / "nan.bvh";
  WriteText(bad, text);
  ExpectInputError(Vbc("motion info " + Quote(bad.string())), bad.string());
}

// An 11,000-deep joint chain crashed `motion info` with a stack overflow (exit 139), and a .bvh
// linked to /dev/zero was read without end (issue 26).
TEST(Cli, DeepBvhAndBvhLinkedToADeviceAreInputErrors) {
  std::string deep = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  for (int j = 1; j < 11000; ++j) deep += "JOINT j" + std::to_string(j) + "\n{\nOFFSET 0 1 0\n";
  for (int j = 0; j < 11000; ++j) deep += "}\n";
  deep += "MOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0\n";
  const fs::path dir = testing::TempDir("cli_bad");
  WriteText(dir / "deep.bvh", deep);
  const CommandResult run = Vbc("motion info " + Quote((dir / "deep.bvh").string()));
  ExpectInputError(run, (dir / "deep.bvh").string());
  EXPECT_NE(run.err.find("levels deep"), std::string::npos) << run.err;
  const fs::path zero = dir / "zero.bvh";
  fs::remove(zero);
  fs::create_symlink("/dev/zero", zero);
  ExpectInputError(Vbc("motion info " + Quote(zero.string())), zero.string());
}

// A root OFFSET of 1e300 was reported against OrbitPathOptions, not the motion file (issue 26).
TEST_F(CliWithSampleActor, HugeRootOffsetNamesTheMotionFile) {
  VBC_REQUIRE_FILE(kBoxing);
  std::string text = ReadText(kBoxing);
  const size_t at = text.find("OFFSET");
  text.replace(at, text.find('\n', at) - at, "OFFSET 1e300 0 0");
  const fs::path bad = testing::TempDir("cli_bad") / "huge_offset.bvh";
  WriteText(bad, text);
  const CommandResult run = Vbc("query create --actor " + Quote(ActorPath().string()) + " --motion " +
                                Quote(bad.string()) + " -o " + Quote((dir_ / "huge_offset.json").string()));
  ExpectInputError(run, bad.string());
  EXPECT_NE(run.err.find("is outside the allowed"), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find("OrbitPathOptions"), std::string::npos) << run.err;
}

TEST_F(CliWithSampleActor, MotionWithUnknownJointsListsThem) {
  const fs::path bad = testing::TempDir("cli_bad") / "unknown_joints.bvh";
  WriteText(bad,
            "HIERARCHY\nROOT Pelvisss\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation "
            "Xrotation Yrotation\n  JOINT Thingamajig\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Xrotation "
            "Yrotation\n    End Site\n    {\n      OFFSET 0 5 0\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame Time: "
            "0.033333\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n");
  const CommandResult run = Vbc("motion retarget --actor " + Quote(ActorPath().string()) + " --motion " + Quote(bad.string()) +
                      " -o " + Quote((dir_ / "never.bvh").string()));
  ExpectInputError(run, bad.string());
  EXPECT_NE(run.err.find("Pelvisss"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("Thingamajig"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir_ / "never.bvh"));
}

TEST(Cli, MissingActorFile) {
  VBC_REQUIRE_FILE(kBoxing);
  const std::string missing = (testing::TempDir("cli_bad") / "no_such_actor.glb").string();
  for (const std::string& args : {"actor info " + Quote(missing),
                                  "motion retarget --actor " + Quote(missing) + " --motion " + Quote(kBoxing.string()) +
                                      " -o " + Quote(missing + ".bvh")}) {
    // CLI11's existence check on file options rejects it before vbc runs, also with exit code 2.
    ExpectInputError(Vbc(args), missing);
  }
}

TEST(Cli, RetrieveMissingQuery) {
  const fs::path dir = testing::TempDir("cli_bad");
  const std::string missing = (dir / "no_such_query.json").string();
  // CLI11's existence check rejects it before vbc runs (exit code 2).
  ExpectInputError(Vbc("retrieve --db " + Quote(dir.string()) + " --query " + Quote(missing) + " -o " +
                       Quote((dir / "never_plan.json").string())),
                   missing);
  EXPECT_FALSE(fs::exists(dir / "never_plan.json"));
}

TEST(Cli, PlanShowOnJsonThatIsNotAPlan) {
  const fs::path bad = testing::TempDir("cli_bad") / "not_a_plan.json";
  WriteText(bad, R"({"fps": 45, "frames": "0:30"})");
  const CommandResult run = Vbc("plan show " + Quote(bad.string()));
  ExpectInputError(run, bad.string());
  EXPECT_NE(run.err.find("vbc-plan"), std::string::npos) << run.err;
}

TEST(Cli, CalibrationWithoutIntrinsicMatrix) {
  const fs::path dir = testing::TempDir("cli_bad") / "calib_without_k";
  fs::create_directories(dir);
  WriteText(dir / "intri.yml",
            "%YAML:1.0\n---\nnames:\n   - \"c0\"\n"
            "dist_c0: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n");
  WriteText(dir / "extri.yml",
            "%YAML:1.0\n---\nnames:\n   - \"c0\"\n"
            "Rot_c0: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
            "T_c0: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ 0., 0., 3. ]\n");
  const CommandResult run = Vbc("camera info " + Quote(dir.string()));
  ExpectInputError(run, (dir / "intri.yml").string());
  EXPECT_NE(run.err.find("K_c0"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace vbc
