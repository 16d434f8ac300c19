#include "vbc/demo/holdout.h"

#include <algorithm>
#include <cstdio>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vbc/raster/image_alpha.h"
#include "vbc/actor/actor_gltf.h"
#include "vbc/database/catalog.h"
#include "vbc/database/db_subset.h"
#include "vbc/database/plate_files.h"
#include "vbc/demo/three_modes.h"
#include "vbc/eval/evaluate.h"
#include "vbc/eval/frame_sequence.h"
#include "vbc/motion/bvh_export.h"
#include "vbc/motion/resample.h"
#include "vbc/pipeline/pose_export.h"
#include "vbc/query/query.h"
#include "vbc/report/report.h"
#include "vbc/util/output_folder.h"
#include "vbc/retrieval/plan_io.h"
#include "vbc/retrieval/retrieve.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

void HoldoutOptions::Check() const {
  if (database.empty()) throw InputError("", "--db", "is required");
  if (camera.empty()) throw InputError("", "--camera", "is required");
  if (output.empty()) throw InputError("", "-o", "is required");
  if (threads < 0) throw InputError("", "--threads", fmt::format("{} must be >= 0", threads));
}

namespace {

void WritePng(const fs::path& path, const cv::Mat& image) {
  WriteFileAtomically(path, [&](const fs::path& tmp) {
    if (!cv::imwrite(tmp.string(), image)) throw InputError(path.string(), "", "cannot write PNG");
  });
}

// [begin, end) of a:b within a sequence of n frames (step 1 only).
std::pair<int, int> Range(const std::string& spec, int n, const std::string& flag) {
  const FrameRange range = ParseFrameRange(spec, flag);
  if (range.step != 1) throw InputError("", flag, fmt::format("'{}': a step is not supported here", spec));
  const std::vector<int> frames = FrameIndices(range, n, flag);
  return {frames.front(), frames.back() + 1};
}

// Undistorts C's images (bilinear) and masks (nearest) onto the same K without distortion.
struct Undistorter {
  explicit Undistorter(const Camera& camera) {
    if (!camera.HasDistortion()) return;
    cv::Mat k = (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
    cv::Mat d(1, 5, CV_64F);
    for (int i = 0; i < 5; ++i) d.at<double>(i) = camera.dist[i];
    cv::initUndistortRectifyMap(k, d, cv::Mat(), k, cv::Size(camera.width, camera.height), CV_32FC1, map_x, map_y);
  }
  cv::Mat Apply(const cv::Mat& image, int interpolation) const {
    if (map_x.empty()) return image;
    cv::Mat out;
    cv::remap(image, out, map_x, map_y, interpolation, cv::BORDER_CONSTANT);
    return out;
  }
  cv::Mat map_x, map_y;
};

// Mean IoU of each result frame's alpha (> 127) with the truth's mask.
double AlphaIou(const fs::path& result, const fs::path& truth) {
  const FrameSequence r = OpenFrameSequence(result), t = OpenFrameSequence(truth);
  if (r.num_frames() != t.num_frames()) throw InputError(result.string(), "", "frame count differs from the truth's");
  double sum = 0;
  for (int i = 0; i < r.num_frames(); ++i) {
    const EvalFrame a = LoadFrame(r, i), b = LoadFrame(t, i);
    const double united = cv::countNonZero(a.mask | b.mask);
    sum += united > 0 ? cv::countNonZero(a.mask & b.mask) / united : 1.0;
  }
  return r.num_frames() > 0 ? sum / r.num_frames() : 0;
}

}  // namespace

Json RunHoldout(const HoldoutOptions& o) {
  o.Check();
  Timer total;
  Json seconds;
  const fs::path out = o.output;
  CheckOutsideInputs(out, {o.database});  // its source_db/, truth/ and results never go into the database
  CreateFolder(out);
  const Database db = Database::Open(o.database, /*read_only=*/true);
  if (!db.tracked()) throw InputError(o.database.string(), "", "is not tracked: track it first (vbc track)");
  int held = -1;
  std::vector<std::string> names;
  for (int c = 0; c < db.NumCameras(); ++c) {
    names.push_back(db.Cameras()[c].name);
    if (db.Cameras()[c].name == o.camera) held = c;
  }
  if (held < 0) throw InputError(o.database.string(), "--camera", fmt::format("no camera '{}' (the database has: {})", o.camera, fmt::join(names, ", ")));
  if (db.NumCameras() < 2) throw InputError(o.database.string(), "", "has one camera only: nothing is left to synthesize from");
  const std::vector<SequenceInfo> sequences = db.Sequences();
  const auto seq_it = o.sequence.empty() ? sequences.begin()
                                         : std::find_if(sequences.begin(), sequences.end(), [&](const SequenceInfo& s) { return s.name == o.sequence; });
  if (seq_it == sequences.end()) throw InputError(o.database.string(), "--sequence", fmt::format("no sequence '{}'", o.sequence));
  const SequenceInfo sequence = *seq_it;
  std::pair<int, int> holdout{0, 0};
  if (!o.holdout_frames.empty()) holdout = Range(o.holdout_frames, sequence.num_frames, "--holdout-frames");
  const std::pair<int, int> frames = !o.frames.empty()           ? Range(o.frames, sequence.num_frames, "--frames")
                                     : !o.holdout_frames.empty() ? holdout
                                                                 : std::make_pair(0, sequence.num_frames);
  if (frames.second - frames.first < 2) throw InputError("", "--frames", "the query needs at least 2 frames");

  // The actor must be seen by another camera than C in the query frames.
  int seen_elsewhere = 0;
  for (int f = frames.first; f < frames.second && seen_elsewhere == 0; ++f)
    for (int c = 0; c < db.NumCameras(); ++c)
      if (c != held && cv::countNonZero(db.ReadMask(sequence.id, f, c)) > 0) ++seen_elsewhere;
  if (seen_elsewhere == 0)
    throw InputError(o.database.string(), fmt::format("camera '{}'", o.camera),
                     fmt::format("is the only camera whose masks show the actor in frames {}:{} of '{}': no other camera to synthesize it from",
                                 frames.first, frames.second, sequence.name));

  // 1. The source database.
  Timer timer;
  const fs::path source_db = out / "source_db";
  fs::remove_all(source_db);
  SubsetOptions subset;
  subset.exclude_camera = o.camera;
  subset.holdout_sequence = o.holdout_frames.empty() ? "" : sequence.name;
  subset.holdout_begin = holdout.first;
  subset.holdout_end = holdout.second;
  subset.quiet = o.quiet;
  WriteDatabaseSubset(subset, o.database, source_db);
  seconds["source_db"] = timer.ElapsedSeconds();

  // 2. The truth: C's frames, undistorted.
  timer.Restart();
  const Camera& held_camera = db.Cameras()[held];
  const Undistorter undistort(held_camera);
  const fs::path truth = out / "truth";
  fs::remove_all(truth);
  CreateFolder(truth / "masks");
  CreateFolder(truth / "backdrop");
  std::vector<cv::Mat> images;
  for (int f = frames.first; f < frames.second; ++f) {
    const std::string name = fmt::format("frame_{:06d}.png", f - frames.first);
    const cv::Mat image = undistort.Apply(db.ReadImage(sequence.id, f, held), cv::INTER_LINEAR);
    const cv::Mat mask = undistort.Apply(db.ReadMask(sequence.id, f, held), cv::INTER_NEAREST) > 127;
    const cv::Mat rgba = BgraWithAlpha(image, mask);
    WritePng(truth / name, rgba);
    WritePng(truth / "masks" / name, mask);
    images.push_back(image);
  }
  cv::Mat plate = db.ReadPlate(held);
  plate = plate.empty() ? MedianPlate(images) : undistort.Apply(plate, cv::INTER_LINEAR);
  for (size_t i = 0; i < images.size(); ++i) WritePng(truth / "backdrop" / fmt::format("frame_{:06d}.png", i), plate);
  seconds["truth"] = timer.ElapsedSeconds();

  // 3. The query: the sequence's tracked poses from C's calibration.
  const Actor actor = LoadDatabaseActor(db, "");
  WriteBvh(out / "query_motion.bvh", SequencePosesMotion(db, PoseKind::kTracked, sequence.id, actor.skeleton));
  Query query;
  query.motion_file = fs::absolute(out / "query_motion.bvh");
  query.frames = fmt::format("{}:{}", frames.first, frames.second);
  query.fps = sequence.fps;
  query.width = held_camera.width;
  query.height = held_camera.height;
  Camera target = held_camera;
  target.dist = {0, 0, 0, 0, 0};
  query.camera = target;
  query.provenance = {{"created_by", "vbc eval holdout"}, {"database", fs::absolute(o.database).string()},
                      {"camera", o.camera}, {"sequence", sequence.name}};
  WriteQuery(out / "query.json", query);

  // 4. Retrieval from the source database.
  timer.Restart();
  RetrieveCommandOptions retrieve;
  retrieve.database = source_db;
  retrieve.query = out / "query.json";
  retrieve.output = out / "plan.json";
  retrieve.timeline = out / "plan.png";
  retrieve.threads = o.threads;
  retrieve.quiet = o.quiet;
  const Plan plan = RunRetrieve(retrieve);
  seconds["retrieve"] = timer.ElapsedSeconds();

  // 5. Synthesis in the three modes.
  const ThreeModesResult synthesized = SynthesizeThreeModes(out / "plan.json", (truth / "backdrop").string(), out, o.threads, o.quiet);
  seconds.update(synthesized.seconds);

  // 6. Evaluation against C's images, 7. the report and the summary.
  timer.Restart();
  EvalOptions eval_options;
  eval_options.progress.quiet = o.quiet;
  const std::vector<std::pair<std::string, fs::path>>& results = synthesized.results;
  const EvalSummary eval = Evaluate(eval_options, results, truth, out / "eval");
  Json metrics = EvalSummaryJson(eval_options, eval).at("modes");
  for (const auto& [name, folder] : results) metrics[name]["alpha_iou"] = AlphaIou(folder, truth);
  ReportOptions report_options;
  report_options.title = fmt::format("vbc eval holdout: camera {} of {}", o.camera, o.database.filename().string());
  ReportInputs report_inputs;
  report_inputs.eval_dir = out / "eval";
  report_inputs.truth = truth;
  report_inputs.results = results;
  report_inputs.plan = out / "plan.json";
  WriteReport(report_options, report_inputs, out / "report.html");
  seconds["eval"] = timer.ElapsedSeconds();
  seconds["total"] = total.ElapsedSeconds();

  Json summary;
  summary["format"] = "vbc-holdout";
  summary["database"] = fs::absolute(o.database).string();
  summary["camera"] = o.camera;
  summary["sequence"] = sequence.name;
  summary["frames"] = fmt::format("{}:{}", frames.first, frames.second);
  summary["holdout_frames"] = o.holdout_frames;
  summary["undistorted"] = held_camera.HasDistortion();
  summary["plan"] = PlanToJson(plan).at("summary");
  summary["metrics"] = metrics;
  summary["seconds"] = seconds;
  WriteBytesAtomically(out / "summary.json", summary.dump(2) + "\n");
  if (!o.quiet) std::printf("%s", EvalSummaryText(eval).c_str());
  return summary;
}

}  // namespace vbc
