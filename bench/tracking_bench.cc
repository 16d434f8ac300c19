// Performance capture (paper §4) per time step, 8 cameras at 640x480 on 2 threads.
//
// Setup (once, about 20 s): the sample actor filmed by the small8 rig (8 cameras, 640x480, 30 fps)
// performing builtin:walk, 16 frames, untracked (`vbc studio capture --untracked`); every frame's
// masks, grey and colour images read as `vbc track` reads them.
//
// BM_TrackTimeStep: one time step tracked from the previous one (prediction, optical-flow targets,
// the colour model followed to the previous time step, correspondences, Levenberg-Marquardt), as
// TrackSequence runs it after the first frame; reports s_per_step. BM_Term/<name>: one evaluation
// of an energy term with its Jacobian at a tracked pose (the solver evaluates each term once per
// iteration), reports residuals. BM_MaskField: the distance fields of one camera's mask.
// BM_FlowTargets: the optical-flow targets of one time step (all cameras). BM_SurfaceColours: the
// colour model's observation of one time step (all cameras). BM_GlobalSearch: the first frame's
// search (8 orientations, limbs).
// BM_TrackSequence/<backward>: TrackSequence on all 16 frames, without or with the backward pass;
// reports s_per_step (a time step after the first, both passes) and s_first_frame.
// BM_ActorFitStep/<refit>: actor fitting's unit of work, one candidate shape of the shape step
// (the template shaped, its poses moved onto it, refitted briefly when refit = 1, and the
// silhouette IoU of 4 time steps x 8 cameras read); a shape step is about 150 of these.
// BM_ActorShapeApply: a shape applied to the template's mesh and skeleton.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "vbc/actor/sample_actor.h"
#include "vbc/database/catalog.h"
#include "vbc/pipeline/capture.h"
#include "vbc/tracking/actor_fit.h"
#include "vbc/tracking/flow_targets.h"
#include "vbc/tracking/initialization.h"
#include "vbc/pipeline/track_inputs.h"
#include "vbc/tracking/sequence_tracker.h"
#include "vbc/tracking/surface_colours.h"
#include "vbc/tracking/visibility.h"
#include "vbc/util/parallel.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;
constexpr int kThreads = 2;
constexpr int kFrames = 16;

struct Setup {
  std::unique_ptr<Actor> actor;
  std::vector<Camera> cameras;
  std::vector<cv::Mat> masks0;                 // frame 0's masks (for BM_MaskField)
  std::vector<FrameObservation> observations;  // per frame
  std::vector<Pose> true_poses;                // to start the per-term evaluations near the answer
  std::unique_ptr<FrameTracker> tracker;
};

Setup& GetSetup() {
  static Setup* setup = [] {
    auto* s = new Setup;
    s->actor = std::make_unique<Actor>(BuildSampleActor(SampleActorOptions{}, nullptr));
    const fs::path dir = fs::temp_directory_path() / "vbc_tracking_bench";
    fs::remove_all(dir);
    CaptureOptions capture;
    capture.motions = {"builtin:walk"};
    capture.frames = std::to_string(kFrames);
    capture.fps = 30;
    capture.untracked = true;
    capture.quiet = true;
    CaptureDatabase(capture, *s->actor, dir / "db");
    const Database db = Database::Open(dir / "db");
    s->cameras = db.Cameras();
    s->tracker = std::make_unique<FrameTracker>(TrackerOptions{}, *s->actor, s->cameras);
    const int id = db.Sequences().front().id;
    for (int c = 0; c < db.NumCameras(); ++c) s->masks0.push_back(db.ReadMask(id, 0, c));
    for (int f = 0; f < kFrames; ++f) {
      s->observations.push_back(ReadTrackObservation(db, id, f, s->tracker->options()));
      s->true_poses.push_back(db.LoadFramePose(id, f, PoseKind::kTrue)->pose);
    }
    fs::remove_all(dir);
    return s;
  }();
  return *setup;
}

void BM_TrackTimeStep(benchmark::State& state) {
  ThreadLimit limit(kThreads);
  Setup& s = GetSetup();
  const FrameTracker& tracker = *s.tracker;
  // Frames 0 and 1 tracked once, then each iteration tracks frame 2 + (i mod 12) from its two
  // predecessors' true parameters (what a running track has).
  const PoseParameterization& param = tracker.parameterization();
  int i = 0;
  double seconds = 0;
  for (auto _ : state) {
    const int f = 2 + (i++ % (kFrames - 2));
    const std::vector<double> a = ParametersFromPose(param, s.true_poses[f - 2]);
    const std::vector<double> b = ParametersFromPose(param, s.true_poses[f - 1]);
    std::vector<double> prediction = b;
    for (size_t k = 0; k < b.size(); ++k) prediction[k] += b[k] - a[k];
    Timer timer;
    const std::vector<PointTarget> flow = FlowTargets(tracker, s.true_poses[f - 1], s.observations[f - 1], s.observations[f]);
    const SurfaceColours colours = ObserveSurfaceColours(tracker, s.observations[f - 1], s.true_poses[f - 1], tracker.options().colour_max_change);
    const FrameFit fit = tracker.Fit(s.observations[f], prediction, &prediction, flow, 0, FitStage::kAll, &colours);
    seconds += timer.ElapsedSeconds();
    benchmark::DoNotOptimize(fit.energy);
  }
  state.counters["s_per_step"] = seconds / state.iterations();
}
BENCHMARK(BM_TrackTimeStep)->Unit(benchmark::kMillisecond)->Iterations(12)->UseRealTime();

// One term's evaluation with Jacobian at frame 5's true pose.
void BM_TrackSequence(benchmark::State& state) {
  ThreadLimit limit(kThreads);
  Setup& s = GetSetup();
  // The whole of TrackSequence on the 16 frames: the first frame's global search, the forward
  // pass, and (Arg 1) the backward pass; s_per_step = a later time step's both passes.
  TrackerOptions options = s.tracker->options();
  options.backward_pass = state.range(0) != 0;
  const FrameTracker tracker(options, *s.actor, s.cameras);
  double per_step = 0, first = 0;
  int revised = 0;
  for (auto _ : state) {
    const std::vector<TrackedFrame> frames = TrackSequence(tracker, kFrames, [&](int f) { return s.observations[f]; }, {});
    first = frames[0].seconds;
    per_step = 0;
    revised = 0;
    for (int f = 1; f < kFrames; ++f) {
      per_step += frames[f].seconds / (kFrames - 1);
      revised += frames[f].status == FrameStatus::kRevised;
    }
  }
  state.counters["s_per_step"] = per_step;
  state.counters["s_first_frame"] = first;
  state.counters["revised"] = revised;
}
BENCHMARK(BM_TrackSequence)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

void BM_Term(benchmark::State& state) {
  ThreadLimit limit(kThreads);
  Setup& s = GetSetup();
  const FrameTracker& tracker = *s.tracker;
  const int f = 5;
  const std::vector<double> x = ParametersFromPose(tracker.parameterization(), s.true_poses[f]);
  const TermContext context{&tracker.model(), &tracker.base(), &s.cameras};
  std::vector<const MaskField*> fields;
  for (const MaskField& m : s.observations[f].masks) fields.push_back(&m);
  std::unique_ptr<ModelTerm> term;
  const int which = static_cast<int>(state.range(0));
  if (which == 0) {
    term = std::make_unique<SilhouetteTerm>(context, fields, tracker.sample_vertices(), 1.0, 3.0);
    state.SetLabel("silhouette");
  } else if (which == 1) {
    // Rim vertices and outline matches as FrameTracker finds them: a zero-iteration fit does it.
    std::vector<RimVertex> rim;
    std::vector<OutlineMatch> matches;
    for (int c = 0; c < static_cast<int>(s.cameras.size()); ++c) {
      for (size_t k = 0; k < 250 && k < tracker.sample_vertices().size(); ++k) rim.push_back({c, tracker.sample_vertices()[k * 3 % tracker.sample_vertices().size()]});
      for (size_t k = 0; k < 200 && k < s.observations[f].masks[c].contour.size(); ++k)
        matches.push_back({c, tracker.sample_vertices()[k], s.observations[f].masks[c].contour[k]});
    }
    term = std::make_unique<ContourTerm>(context, fields, rim, matches, 1.0, 1.0, 3.0);
    state.SetLabel("contour (250 rim + 200 outline per camera)");
  } else if (which == 2) {
    const std::vector<PointTarget> flow = FlowTargets(tracker, s.true_poses[f - 1], s.observations[f - 1], s.observations[f]);
    term = std::make_unique<PointTerm>(context, flow, 1.0, 1.0, 3.0, "flow");
    state.SetLabel("flow");
  } else if (which == 3) {
    std::vector<PointTarget> keypoints;
    for (int c = 0; c < static_cast<int>(s.cameras.size()); ++c) {
      for (int j = 0; j < kNumCanonicalJoints; ++j) keypoints.push_back({c, true, s.actor->canonical_joints[j], Vec2d(320, 240), 1.0});
    }
    term = std::make_unique<PointTerm>(context, keypoints, 1.0, 6.0, 18.0, "keypoints");
    state.SetLabel("keypoints (16 joints x 8 cameras)");
  } else if (which == 5) {
    // The vertices the cameras see, each with the colour frame 4 showed it in.
    const TrackerOptions& options = tracker.options();
    const SurfaceColours colours = ObserveSurfaceColours(tracker, s.observations[f - 1], s.true_poses[f - 1], options.colour_max_change);
    std::vector<Vec3f> positions;
    SkinMesh(s.actor->mesh.positions, {}, s.actor->weights, SkinningTransforms(s.actor->skeleton, s.true_poses[f]), &positions, nullptr);
    std::vector<ColourSample> samples;
    std::vector<const cv::Mat*> images;
    for (int c = 0; c < static_cast<int>(s.cameras.size()); ++c) {
      const RasterBuffers buffers = RasterizeDepth(s.cameras[c], positions, s.actor->mesh.faces);
      for (const ColourSample& v : tracker.VisibleColourSamples(c, positions, buffers, colours)) samples.push_back(v);
      images.push_back(&s.observations[f].colour[c]);
    }
    term = std::make_unique<ColourTerm>(context, images, samples, 1.0, options.colour_sigma, options.colour_huber);
    state.SetLabel("colour");
  } else {
    std::vector<MarkerTarget> markers;
    for (int j = 0; j < kNumCanonicalJoints; ++j) markers.push_back({s.actor->canonical_joints[j], Vec3d::Zero(), 1.0});
    term = std::make_unique<MarkerTerm>(context, markers, 1.0, 0.03, 0.09);
    state.SetLabel("markers (16 joints)");
  }
  std::vector<double> residuals(term->num_residuals());
  std::vector<double> jacobian(static_cast<size_t>(term->num_residuals()) * x.size());
  const double* params[] = {x.data()};
  double* jacobians[] = {jacobian.data()};
  for (auto _ : state) {
    term->Evaluate(params, residuals.data(), jacobians);
    benchmark::DoNotOptimize(residuals.data());
  }
  state.counters["residuals"] = term->num_residuals();
}
BENCHMARK(BM_Term)->DenseRange(0, 5)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MaskField(benchmark::State& state) {
  Setup& s = GetSetup();
  for (auto _ : state) {
    MaskField field = MakeMaskField(s.masks0[0], 4);
    benchmark::DoNotOptimize(field.area);
  }
}
BENCHMARK(BM_MaskField)->Unit(benchmark::kMillisecond);

void BM_FlowTargets(benchmark::State& state) {
  ThreadLimit limit(kThreads);
  Setup& s = GetSetup();
  for (auto _ : state) {
    const std::vector<PointTarget> flow = FlowTargets(*s.tracker, s.true_poses[4], s.observations[4], s.observations[5]);
    benchmark::DoNotOptimize(flow.size());
    state.counters["targets"] = static_cast<double>(flow.size());
  }
}
BENCHMARK(BM_FlowTargets)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SurfaceColours(benchmark::State& state) {
  ThreadLimit limit(kThreads);
  Setup& s = GetSetup();
  for (auto _ : state) {
    const SurfaceColours colours = ObserveSurfaceColours(*s.tracker, s.observations[5], s.true_poses[5], s.tracker->options().colour_max_change);
    benchmark::DoNotOptimize(colours.colour.data());
    state.counters["known"] = colours.NumKnown();
  }
}
BENCHMARK(BM_SurfaceColours)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GlobalSearch(benchmark::State& state) {
  ThreadLimit limit(kThreads);
  Setup& s = GetSetup();
  for (auto _ : state) {
    const FrameFit fit = GlobalSearch(*s.tracker, s.observations[0], {}, 2);
    benchmark::DoNotOptimize(fit.energy);
    state.counters["iou"] = fit.mean_iou;
  }
}
BENCHMARK(BM_GlobalSearch)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

void BM_ActorFitStep(benchmark::State& state) {
  ThreadLimit limit(kThreads);
  Setup& s = GetSetup();
  const ActorShaper shaper(*s.actor, "sample");
  ActorFitOptions options;
  options.refit_solver_iterations = state.range(0) ? ActorFitOptions{}.refit_solver_iterations : 0;
  std::vector<FrameObservation> observations;
  ShapePoses poses;
  for (int f : {2, 6, 10, 14}) {
    observations.push_back(s.observations[f]);
    poses.x.push_back(ParametersFromPose(s.tracker->parameterization(), s.true_poses[f]));
  }
  const ShapeObjective objective(options, shaper, s.cameras, observations, poses);
  ActorShape candidate;
  candidate.length(LengthGroup::kThigh) = 1.05;
  candidate.girth(GirthGroup::kArms) = 0.95;
  for (auto _ : state) {
    const double cost = objective.Cost(candidate);
    benchmark::DoNotOptimize(cost);
    state.counters["cost"] = cost;
  }
  state.SetLabel(state.range(0) ? "poses refitted" : "poses fixed");
}
BENCHMARK(BM_ActorFitStep)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

void BM_ActorShapeApply(benchmark::State& state) {
  Setup& s = GetSetup();
  const ActorShaper shaper(*s.actor, "sample");
  ActorShape shape;
  shape.length(LengthGroup::kUpperArm) = 1.1;
  shape.girth(GirthGroup::kTorso) = 1.05;
  Actor shaped = *s.actor;
  for (auto _ : state) {
    shaper.Apply(shape, &shaped);
    benchmark::DoNotOptimize(shaped.mesh.positions.data());
  }
}
BENCHMARK(BM_ActorShapeApply)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vbc

BENCHMARK_MAIN();
