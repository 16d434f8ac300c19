// The `vbc` binary end to end: help texts, actor/motion/preview/camera commands on real files, and
// bad inputs (exit code 2 and a message naming the file).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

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

// Runs `vbc <args>` (args already shell-quoted where needed), capturing stdout and stderr.
CommandResult Vbc(const std::string& args) {
  static int counter = 0;
  const fs::path dir = testing::TempDir("cli_runs");
  const fs::path out = dir / ("out" + std::to_string(counter) + ".txt");
  const fs::path err = dir / ("err" + std::to_string(counter++) + ".txt");
  const std::string command = Quote(VBC_EXE) + " --log-level warn " + args + " >" + Quote(out.string()) +
                              " 2>" + Quote(err.string());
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

// PNG signature and IHDR size.
bool PngSize(const fs::path& path, int* width, int* height) {
  const std::string s = ReadText(path);
  if (s.size() < 24 || s.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return false;
  auto be32 = [&](size_t at) {
    return (static_cast<uint8_t>(s[at]) << 24) | (static_cast<uint8_t>(s[at + 1]) << 16) |
           (static_cast<uint8_t>(s[at + 2]) << 8) | static_cast<uint8_t>(s[at + 3]);
  };
  *width = static_cast<int>(be32(16));
  *height = static_cast<int>(be32(20));
  return true;
}

TEST(Cli, HelpListsCommandsAndOptions) {
  const CommandResult top = Vbc("--help");
  EXPECT_EQ(top.exit_code, 0) << top.err;
  for (const char* word : {"actor", "motion", "preview", "camera", "--threads"}) {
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
      {"camera info", {"--json"}}};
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
