// Sharded synthesis (synth_shards.h): 4 frame ranges assembled give byte-identical frames to one
// run, with its summary's counts; the assembly refuses a missing or incomplete range; a range
// killed and run again assembles to the same frames.
#include "vbc/synthesis/synth_shards.h"

#include "vbc/synthesis/synth_test_util.h"
#include "vbc/util/sha256.h"

namespace vbc::synth_test {
namespace {

TEST_F(SynthTest, FourAssembledFrameRangesEqualOneRun) {
  const fs::path out = *dir_ / "sharded";
  fs::remove_all(out);
  auto range = [&](int index) {
    SynthCommandOptions o = SynthCommand("unused", "", 2);
    o.output = out;
    o.shard = {index, 4};
    RunSynth(o);
  };
  for (int i : {0, 1, 3}) range(i);
  // Range 2 is missing, then killed (no summary.json yet: incomplete).
  std::string message = testing::InputErrorMessage([&] { AssembleSynth({out}); });
  EXPECT_NE(message.find("frames-2-of-4"), std::string::npos) << message;
  EXPECT_NE(message.find("missing"), std::string::npos) << message;
  fs::create_directories(SynthShardFolder(out, {2, 4}));
  message = testing::InputErrorMessage([&] { AssembleSynth({out}); });
  EXPECT_NE(message.find("incomplete"), std::string::npos) << message;
  range(2);  // the rerun of the killed range

  AssembleOptions assemble;
  assemble.output = out;
  assemble.write_video = false;
  const Json summary = AssembleSynth(assemble);
  EXPECT_FALSE(fs::exists(out / "shards"));
  EXPECT_EQ(summary["frames"], kQueryFrames);
  for (const char* key : {"holes", "blended_frames", "filtered_frames", "empty_frames", "mode", "options", "color_fits"})
    EXPECT_EQ(summary[key], (*full_summary_)[key]) << key;
  for (int t = 0; t < kQueryFrames; ++t)
    EXPECT_EQ(FileSha256Hex(out / FrameName(t)), FileSha256Hex(*dir_ / "full" / FrameName(t))) << "frame " << t;
  // A second assembly into the finished result is refused (the ranges are gone anyway).
  EXPECT_THROW(AssembleSynth(assemble), InputError);
}

}  // namespace
}  // namespace vbc::synth_test
