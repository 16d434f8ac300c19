// Retrieval (paper §5) on a database of 100,000 frame-views: 10 sequences x 1000 frames x 10
// cameras, and a 1000-frame query, single-threaded. Target: candidates + visibility ranking + both
// matching stages (+ heads, transitions, baseline) <= 1 ms per target frame.
//
// The database is synthetic but shaped like a capture: the sample actor performs ten built-in
// basic motions (1000 frames each at 45 fps, several cycles), seen by a ring of 10 cameras at two
// heights; registered joints come from forward kinematics, and visibility bitsets from a
// back-face test of the posed mesh against each camera (a rasterized z-buffer would also remove
// self-occluded facets; back-facing keeps the setup at seconds rather than minutes). The query is
// a kick and a punch sequence (1000 frames) seen along an orbit.
//
// Reported separately: database preparation (sigma_j, normalizers, pose groups, links), and the
// floor: one brute-force pass of D over all 100,000 frame-views per target frame. The counter
// `ratio_to_floor` = retrieval time / floor time.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include "vbc/actor/sample_actor.h"
#include "vbc/body/skinning.h"
#include "vbc/motion/basic_motions.h"
#include "vbc/motion/retarget.h"
#include "vbc/retrieval/retrieval.h"
#include "vbc/util/parallel.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace {

constexpr int kSequences = 10;
constexpr int kFramesPerSequence = 1000;
constexpr int kCameras = 10;
constexpr int kQueryFrames = 1000;

std::vector<Camera> Ring(int count) {
  std::vector<Camera> cameras;
  for (int c = 0; c < count; ++c) {
    const double a = 2 * M_PI * c / count;
    cameras.push_back(LookAtCamera("cam" + std::to_string(c), Vec3d(3.5 * std::sin(a), c % 2 ? 2.2 : 1.0, 3.5 * std::cos(a)),
                                   Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, 640, 480));
  }
  return cameras;
}

Motion OnActor(const Actor& actor, const std::string& name, int frames) {
  BasicMotionOptions options;
  options.fps = 45;
  options.duration_s = (frames - 1) / 45.0;
  Motion m = RetargetMotion(RetargetOptions{}, MakeBasicMotion(name, options), actor);
  m.frames.resize(std::min<int>(frames, m.num_frames()));
  return m;
}

// Facets whose posed normal faces the camera.
void BackFaceVisibility(const Actor& actor, const std::vector<Vec3f>& positions, const Vec3d& eye,
                        uint64_t* words) {
  const Vec3f e = eye.cast<float>();
  for (int f = 0; f < actor.mesh.num_faces(); ++f) {
    const Vec3i& t = actor.mesh.faces[f];
    const Vec3f& a = positions[t[0]];
    const Vec3f n = (positions[t[1]] - a).cross(positions[t[2]] - a);
    if (n.dot(e - a) > 0) words[f >> 6] |= uint64_t{1} << (f & 63);
  }
}

struct Setup {
  std::unique_ptr<Actor> actor;
  RetrievalDatabase db;
  QueryFeatures query;
  double build_seconds = 0, prepare_ms = 0, floor_ms_per_frame = 0;
};

const Setup* GetSetup() {
  static const std::unique_ptr<Setup> setup = []() -> std::unique_ptr<Setup> {
    const SampleActorOptions options;
    if (!std::filesystem::exists(options.mesh_file)) return nullptr;
    auto s = std::make_unique<Setup>();
    Timer timer;
    s->actor = std::make_unique<Actor>(BuildSampleActor(options, nullptr));
    const Actor& actor = *s->actor;
    const std::vector<Camera> cameras = Ring(kCameras);
    const std::vector<std::string> names = {"walk", "run", "hop", "jump", "kick", "punch", "punch_both", "wave", "twist", "punch_updown"};
    FrameViewArrays arrays;
    arrays.num_facets = actor.mesh.num_faces();
    arrays.words_per_view = (arrays.num_facets + 63) / 64;
    const size_t total = size_t{kSequences} * kFramesPerSequence * kCameras;
    arrays.sequence_ids.resize(total);
    arrays.frames.resize(total);
    arrays.cameras.resize(total);
    arrays.joints.resize(total * kNumCanonicalJoints * 3);
    arrays.camera_centers.resize(total * 3);
    arrays.visibility.assign(total * arrays.words_per_view, 0);
    std::vector<SequenceInfo> sequences;
    std::vector<float> facing(size_t{kSequences} * kFramesPerSequence);  // world facing per frame
    for (int q = 0; q < kSequences; ++q) {
      const Motion m = OnActor(actor, names[q], kFramesPerSequence);
      SequenceInfo info;
      info.id = q + 1;
      info.name = names[q];
      info.num_frames = kFramesPerSequence;
      info.fps = 45;
      sequences.push_back(info);
      ParallelFor(kFramesPerSequence, [&](int64_t f) {
        const Pose& pose = m.frames[std::min<int64_t>(f, m.num_frames() - 1)];
        const std::vector<Rigid3d> world = ForwardKinematics(actor.skeleton, pose);
        CanonicalJointPositions joints;
        for (int c = 0; c < kNumCanonicalJoints; ++c) joints[c] = world[actor.canonical_joints[c]].translation();
        const Vec3d forward = BodyFacingInWorld(joints);
        facing[size_t{static_cast<size_t>(q)} * kFramesPerSequence + f] = static_cast<float>(std::atan2(forward.x(), forward.z()));
        std::vector<Vec3f> positions;
        SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, pose), &positions, nullptr);
        for (int c = 0; c < kCameras; ++c) {
          const size_t i = (size_t{static_cast<size_t>(q)} * kFramesPerSequence + f) * kCameras + c;
          arrays.sequence_ids[i] = info.id;
          arrays.frames[i] = static_cast<int>(f);
          arrays.cameras[i] = c;
          const RegisteredFrame r = RegisterFrame(joints, cameras[c].CenterInWorld());
          for (int j = 0; j < kNumCanonicalJoints; ++j) {
            for (int k = 0; k < 3; ++k) arrays.joints[i * kNumCanonicalJoints * 3 + 3 * j + k] = r.joints[j][k];
          }
          for (int k = 0; k < 3; ++k) arrays.camera_centers[i * 3 + k] = r.camera_center[k];
          BackFaceVisibility(actor, positions, cameras[c].CenterInWorld(), &arrays.visibility[i * arrays.words_per_view]);
        }
      });
    }
    std::vector<std::string> camera_names;
    for (const Camera& c : cameras) camera_names.push_back(c.name);
    s->build_seconds = timer.ElapsedSeconds();

    {
      ThreadLimit one(1);
      Timer prepare;
      s->db = PrepareRetrievalDatabase(RetrievalOptions{}, std::move(arrays), sequences, camera_names, actor.face_faces, "bench");
      SetGroupFacing(RetrievalOptions{}, facing, &s->db);
      s->prepare_ms = prepare.ElapsedMs();
    }

    // Query: kick then punch_leftright, orbiting camera.
    Motion query = OnActor(actor, "kick", kQueryFrames / 2);
    const Motion second = OnActor(actor, "punch_leftright", kQueryFrames - query.num_frames());
    query.frames.insert(query.frames.end(), second.frames.begin(), second.frames.end());
    const int n = query.num_frames();
    s->query.registered.resize(n);
    s->query.visible.assign(n, FacetBitset(actor.mesh.num_faces()));
    s->query.facing.resize(n);
    ParallelFor(n, [&](int64_t t) {
      const double a = 2 * M_PI * t / n + 0.3;
      const Vec3d eye(3.0 * std::sin(a), 1.6, 3.0 * std::cos(a));
      const std::vector<Rigid3d> world = ForwardKinematics(actor.skeleton, query.frames[t]);
      CanonicalJointPositions joints;
      for (int c = 0; c < kNumCanonicalJoints; ++c) joints[c] = world[actor.canonical_joints[c]].translation();
      s->query.registered[t] = RegisterFrame(joints, eye);
      const Vec3d forward = BodyFacingInWorld(joints);
      s->query.facing[t] = static_cast<float>(std::atan2(forward.x(), forward.z()));
      std::vector<Vec3f> positions;
      SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, query.frames[t]), &positions, nullptr);
      BackFaceVisibility(actor, positions, eye, s->query.visible[t].words.data());
    });

    // Floor: one brute-force D pass over all frame-views per target frame (single thread).
    {
      ThreadLimit one(1);
      std::vector<float> d;
      Timer floor;
      const int sample = 50;
      for (int t = 0; t < sample; ++t) BruteForceDistances(RetrievalOptions{}, s->db, s->query.registered[t * n / sample], s->query.facing[t * n / sample], &d);
      s->floor_ms_per_frame = floor.ElapsedMs() / sample;
    }
    return s;
  }();
  return setup.get();
}

bool Skip(benchmark::State& state, const Setup* s) {
  if (s != nullptr) return false;
  state.SkipWithError("sample actor mesh absent (/usr/share/assimp/models/Collada/human.zae)");
  return true;
}

void Report(benchmark::State& state, const Setup& s, double ms_per_frame) {
  state.counters["frame_views"] = static_cast<double>(s.db.size());
  state.counters["query_frames"] = s.query.num_frames();
  state.counters["ms_per_frame"] = ms_per_frame;
  state.counters["floor_ms_per_frame"] = s.floor_ms_per_frame;
  state.counters["ratio_to_floor"] = ms_per_frame / s.floor_ms_per_frame;
  state.counters["db_prepare_ms"] = s.prepare_ms;
  state.counters["db_build_s"] = s.build_seconds;
}

// Everything retrieval does per query: candidates, ranking, sequence/frame matching, heads.
void BM_RetrievalTotal(benchmark::State& state) {
  const Setup* s = GetSetup();
  if (Skip(state, s)) return;
  ThreadLimit one(1);
  const RetrievalOptions options;
  double ms = 0;
  int runs = 0;
  for (auto _ : state) {
    Timer t;
    const auto candidates = FindCandidates(options, s->db, s->query);
    const RetrievalPlan plan = MatchSequences(options, s->db, s->query, candidates);
    benchmark::DoNotOptimize(plan.matches.data());
    ms += t.ElapsedMs();
    ++runs;
    state.counters["seq_to_seq_frames"] = plan.NumFrames(MatchKind::kSequence);
    state.counters["sequences"] = static_cast<double>(plan.sequences.size());
  }
  Report(state, *s, ms / runs / s->query.num_frames());
}
BENCHMARK(BM_RetrievalTotal)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_RetrievalCandidates(benchmark::State& state) {
  const Setup* s = GetSetup();
  if (Skip(state, s)) return;
  ThreadLimit one(1);
  double ms = 0;
  int runs = 0;
  for (auto _ : state) {
    Timer t;
    benchmark::DoNotOptimize(FindCandidates(RetrievalOptions{}, s->db, s->query).data());
    ms += t.ElapsedMs();
    ++runs;
  }
  Report(state, *s, ms / runs / s->query.num_frames());
}
BENCHMARK(BM_RetrievalCandidates)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_RetrievalMatching(benchmark::State& state) {
  const Setup* s = GetSetup();
  if (Skip(state, s)) return;
  ThreadLimit one(1);
  const auto candidates = FindCandidates(RetrievalOptions{}, s->db, s->query);
  double ms = 0;
  int runs = 0;
  for (auto _ : state) {
    Timer t;
    benchmark::DoNotOptimize(MatchSequences(RetrievalOptions{}, s->db, s->query, candidates).matches.data());
    ms += t.ElapsedMs();
    ++runs;
  }
  Report(state, *s, ms / runs / s->query.num_frames());
}
BENCHMARK(BM_RetrievalMatching)->Unit(benchmark::kMillisecond)->Iterations(3);

// The floor on its own: D of one target frame against every frame-view.
void BM_BruteForceDistancePass(benchmark::State& state) {
  const Setup* s = GetSetup();
  if (Skip(state, s)) return;
  std::vector<float> d;
  int t = 0;
  for (auto _ : state) {
    const int q = t++ % s->query.num_frames();
    BruteForceDistances(RetrievalOptions{}, s->db, s->query.registered[q], s->query.facing[q], &d);
    benchmark::DoNotOptimize(d.data());
  }
  state.counters["frame_views"] = static_cast<double>(s->db.size());
}
BENCHMARK(BM_BruteForceDistancePass)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vbc

BENCHMARK_MAIN();
