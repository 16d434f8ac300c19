#include "vbc/retrieval/retrieval.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <numeric>
#include <random>
#include <set>

#include "vbc/actor/actor_gltf.h"
#include "vbc/actor/sample_actor.h"
#include "vbc/actor/sample_actor_test_fixture.h"
#include "vbc/motion/basic_motions.h"
#include "vbc/motion/bvh_export.h"
#include "vbc/motion/retarget.h"
#include "vbc/query/query.h"
#include "vbc/retrieval/plan_io.h"
#include "vbc/retrieval/retrieve.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

// A ring of cameras around the studio centre at two heights (like the paper's rig, small images).
std::vector<Camera> TestRig(int count, int width, int height) {
  std::vector<Camera> cameras;
  for (int c = 0; c < count; ++c) {
    const double a = 2 * M_PI * c / count;
    const double y = c % 2 == 0 ? 1.0 : 2.0;
    cameras.push_back(LookAtCamera(fmt::format("cam{:02d}", c), Vec3d(3.2 * std::sin(a), y, 3.2 * std::cos(a)),
                                   Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, width, height));
  }
  return cameras;
}

Motion BasicOnActor(const Actor& actor, const std::string& name, double fps, int frames) {
  BasicMotionOptions options;
  options.fps = fps;
  Motion m = RetargetMotion(RetargetOptions{}, MakeBasicMotion(name, options), actor);
  if (m.num_frames() > frames) m.frames.resize(frames);
  return m;
}

// Every target: one motion frame seen by one camera.
std::vector<QueryTarget> Targets(const Motion& motion, const Camera& camera) {
  std::vector<QueryTarget> targets;
  for (const Pose& p : motion.frames) targets.push_back({p, camera});
  return targets;
}

// A database's retrieval arrays without images: for every sequence, frame and camera the
// registered joints and the visibility of the posed mesh, computed exactly as the capture does.
struct TestDatabase {
  std::vector<Motion> motions;
  std::vector<SequenceInfo> sequences;
  std::vector<Camera> cameras;
  FrameViewArrays arrays;
};

TestDatabase BuildTestDatabase(const Actor& actor, const std::vector<std::string>& motions,
                               const std::vector<Camera>& cameras, int frames) {
  TestDatabase t;
  t.cameras = cameras;
  t.arrays.num_facets = actor.mesh.num_faces();
  t.arrays.words_per_view = (t.arrays.num_facets + 63) / 64;
  for (size_t s = 0; s < motions.size(); ++s) {
    Motion m = BasicOnActor(actor, motions[s], 30, frames);
    SequenceInfo info;
    info.id = static_cast<int>(s) + 1;
    info.name = motions[s] + "_dir000";
    info.num_frames = m.num_frames();
    info.fps = 30;
    t.sequences.push_back(info);
    std::vector<QueryTarget> targets;
    for (const Pose& p : m.frames) {
      for (const Camera& c : cameras) targets.push_back({p, c});
    }
    const QueryFeatures f = PrepareQueryFeatures(RetrievalOptions{}, actor, targets);
    for (int f_index = 0; f_index < m.num_frames(); ++f_index) {
      for (size_t c = 0; c < cameras.size(); ++c) {
        const size_t i = f_index * cameras.size() + c;
        t.arrays.sequence_ids.push_back(info.id);
        t.arrays.frames.push_back(f_index);
        t.arrays.cameras.push_back(static_cast<int>(c));
        for (const Vec3f& j : f.registered[i].joints) t.arrays.joints.insert(t.arrays.joints.end(), {j.x(), j.y(), j.z()});
        const Vec3f& cc = f.registered[i].camera_center;
        t.arrays.camera_centers.insert(t.arrays.camera_centers.end(), {cc.x(), cc.y(), cc.z()});
        t.arrays.visibility.insert(t.arrays.visibility.end(), f.visible[i].words.begin(), f.visible[i].words.end());
      }
    }
    t.motions.push_back(std::move(m));
  }
  return t;
}

std::vector<std::string> CameraNames(const std::vector<Camera>& cameras) {
  std::vector<std::string> names;
  for (const Camera& c : cameras) names.push_back(c.name);
  return names;
}

RetrievalDatabase Prepare(const RetrievalOptions& options, const TestDatabase& t, const Actor& actor) {
  return PrepareRetrievalDatabase(options, t.arrays, t.sequences, CameraNames(t.cameras), actor.face_faces, "test_db");
}

RetrievalPlan Retrieve(const RetrievalOptions& options, const RetrievalDatabase& db, const QueryFeatures& q) {
  return MatchSequences(options, db, q, FindCandidates(options, db, q));
}

// The whole performance moved rigidly in the world: turned about +Y and translated; cameras too.
void MoveInWorld(double turn_deg, const Vec3d& offset, Motion* motion, std::vector<Camera>* cameras) {
  *motion = RotateMotion(*motion, turn_deg);
  for (Pose& p : motion->frames) p.root_translation += offset;
  Rigid3d world_from_old = Rigid3d::Identity();
  world_from_old.linear() = Eigen::AngleAxisd(turn_deg * M_PI / 180, Vec3d::UnitY()).toRotationMatrix();
  world_from_old.translation() = offset;
  for (Camera& c : *cameras) c.cam_from_world = c.cam_from_world * world_from_old.inverse();
}

class RetrievalTest : public testing::SampleActorTest {
 protected:
  static void SetUpTestSuite() {
    SampleActorTest::SetUpTestSuite();
    if (actor_ == nullptr) return;
    db_ = new TestDatabase(BuildTestDatabase(*actor_, {"walk", "run", "wave", "punch"}, TestRig(8, 240, 180), 60));
  }
  static void TearDownTestSuite() { delete db_; }
  static const Actor& actor() { return *actor_; }
  static const TestDatabase& db() { return *db_; }
  static TestDatabase* db_;
};
TestDatabase* RetrievalTest::db_ = nullptr;

TEST_F(RetrievalTest, ReplayOfADatabaseSequenceRetrievesItFrameForFrame) {
  const RetrievalOptions options;
  const RetrievalDatabase rdb = Prepare(options, db(), actor());
  // Sequence "run" (index 1), frames 5..44, seen by database camera 3.
  Motion replay = db().motions[1];
  replay.frames = std::vector<Pose>(replay.frames.begin() + 5, replay.frames.begin() + 45);
  const QueryFeatures q = PrepareQueryFeatures(options, actor(), Targets(replay, db().cameras[3]));
  const RetrievalPlan plan = Retrieve(options, rdb, q);
  ASSERT_EQ(plan.matches.size(), 40u);
  EXPECT_EQ(plan.NumFrames(MatchKind::kSequence), 40);
  ASSERT_EQ(plan.sequences.size(), 1u);
  EXPECT_EQ(plan.sequences[0].length(), 40);
  for (int t = 0; t < 40; ++t) {
    const int v = plan.matches[t].view;
    EXPECT_EQ(rdb.views.sequence_ids[v], db().sequences[1].id) << t;
    EXPECT_EQ(rdb.views.frames[v], t + 5) << t;
    EXPECT_EQ(rdb.views.cameras[v], 3) << t;
    EXPECT_NEAR(plan.matches[t].distance, 0, 1e-3) << t;
  }
  EXPECT_TRUE(plan.transitions.empty());
}

// Alternates are candidates of other database frames than the match's, best rank first, and
// within one sequence at least alternate_min_gap frames from the match and from each other.
TEST_F(RetrievalTest, AlternatesAreTheBestCandidatesOfOtherFramesApartInTime) {
  Motion kick = BasicOnActor(actor(), "kick", 30, 40);
  const Camera camera = LookAtCamera("new", Vec3d(2.0, 1.5, 2.6), Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, 240, 180);
  for (const int gap : {1, 10}) {
    RetrievalOptions options;
    options.alternates = 3;
    options.alternate_min_gap = gap;
    const RetrievalDatabase rdb = Prepare(options, db(), actor());
    const QueryFeatures q = PrepareQueryFeatures(options, actor(), Targets(kick, camera));
    const std::vector<std::vector<Candidate>> candidates = FindCandidates(options, rdb, q);
    const RetrievalPlan plan = MatchSequences(options, rdb, q, candidates);
    ASSERT_EQ(plan.alternates.size(), plan.matches.size());
    for (size_t t = 0; t < plan.matches.size(); ++t) {
      SCOPED_TRACE(fmt::format("gap {} frame {}", gap, t));
      ASSERT_EQ(plan.alternates[t].size(), 3u) << "100 candidates hold three such frames";
      std::vector<int> chosen = {plan.matches[t].view};
      int last_rank = 0;
      for (const int v : plan.alternates[t]) {
        const auto c = std::find_if(candidates[t].begin(), candidates[t].end(),
                                    [&](const Candidate& k) { return k.view == v; });
        ASSERT_NE(c, candidates[t].end());
        EXPECT_GT(c->rank, last_rank);
        // Every better-ranked candidate is too near the match or an earlier alternate.
        for (const Candidate& k : candidates[t]) {
          if (k.rank <= last_rank || k.rank >= c->rank) continue;
          bool near = false;
          for (const int u : chosen) {
            near |= rdb.sequence_index[u] == rdb.sequence_index[k.view] &&
                    std::abs(rdb.views.frames[u] - rdb.views.frames[k.view]) < gap;
          }
          EXPECT_TRUE(near) << "rank " << k.rank << " was skipped";
        }
        for (const int u : chosen) {
          EXPECT_NE(rdb.group_of_view[u], rdb.group_of_view[v]);
          if (rdb.sequence_index[u] == rdb.sequence_index[v])
            EXPECT_GE(std::abs(rdb.views.frames[u] - rdb.views.frames[v]), gap);
        }
        chosen.push_back(v);
        last_rank = c->rank;
      }
    }
  }
  RetrievalOptions none;
  none.alternates = 0;
  const RetrievalDatabase rdb = Prepare(none, db(), actor());
  const RetrievalPlan plan = Retrieve(none, rdb, PrepareQueryFeatures(none, actor(), Targets(kick, camera)));
  for (const std::vector<int>& a : plan.alternates) EXPECT_TRUE(a.empty());
}

TEST_F(RetrievalTest, RigidMotionOfTheWholeQueryGivesTheSamePlan) {
  const RetrievalOptions options;
  const RetrievalDatabase rdb = Prepare(options, db(), actor());
  // A replay, and a motion that is not in the database (kick) from a camera the rig never had.
  Motion kick = BasicOnActor(actor(), "kick", 30, 60);
  std::vector<Camera> new_camera = {LookAtCamera("new", Vec3d(2.0, 1.5, 2.6), Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, 240, 180)};
  Motion replay = db().motions[0];
  std::vector<Camera> replay_camera = {db().cameras[5]};
  for (auto [motion, cameras] : {std::pair{&replay, &replay_camera}, std::pair{&kick, &new_camera}}) {
    const RetrievalPlan a = Retrieve(options, rdb, PrepareQueryFeatures(options, actor(), Targets(*motion, cameras->front())));
    Motion moved = *motion;
    std::vector<Camera> moved_cameras = *cameras;
    MoveInWorld(137, Vec3d(2.5, 0, -1.25), &moved, &moved_cameras);
    const QueryFeatures qb = PrepareQueryFeatures(options, actor(), Targets(moved, moved_cameras.front()));
    const RetrievalPlan b = Retrieve(options, rdb, qb);
    ASSERT_EQ(a.matches.size(), b.matches.size());
    int same = 0;
    for (size_t t = 0; t < a.matches.size(); ++t) same += a.matches[t].view == b.matches[t].view;
    // Registration removes the rigid motion; the only difference left is rasterization of the moved
    // mesh (a few silhouette pixels), which can swap near-tied visibility ranks.
    EXPECT_GE(same, static_cast<int>(0.95 * a.matches.size())) << motion->num_frames();
    EXPECT_EQ(a.NumFrames(MatchKind::kSequence) > 0, b.NumFrames(MatchKind::kSequence) > 0);
  }
  // With the world-facing (lighting) term, a translation still changes nothing; a turn changes the
  // facing term by design (lights stay put), so that check runs without it above.
  {
    RetrievalDatabase lit = Prepare(options, db(), actor());
    std::vector<float> facing(lit.num_groups(), 0.0f);  // the test motions face +Z
    SetGroupFacing(options, facing, &lit);
    Motion shifted = kick;
    for (Pose& p : shifted.frames) p.root_translation += Vec3d(1.5, 0, -2.0);
    std::vector<Camera> shifted_camera = new_camera;
    Rigid3d shift = Rigid3d::Identity();
    shift.translation() = Vec3d(1.5, 0, -2.0);
    shifted_camera[0].cam_from_world = shifted_camera[0].cam_from_world * shift.inverse();
    const RetrievalPlan a = Retrieve(options, lit, PrepareQueryFeatures(options, actor(), Targets(kick, new_camera[0])));
    const RetrievalPlan b = Retrieve(options, lit, PrepareQueryFeatures(options, actor(), Targets(shifted, shifted_camera[0])));
    int same = 0;
    for (size_t t = 0; t < a.matches.size(); ++t) same += a.matches[t].view == b.matches[t].view;
    EXPECT_GE(same, static_cast<int>(0.95 * a.matches.size()));
  }
  // The replay itself is exactly the same.
  const RetrievalPlan a = Retrieve(options, rdb, PrepareQueryFeatures(options, actor(), Targets(replay, replay_camera[0])));
  Motion moved = replay;
  std::vector<Camera> moved_cameras = replay_camera;
  MoveInWorld(-70, Vec3d(-1, 0, 3), &moved, &moved_cameras);
  const RetrievalPlan b = Retrieve(options, rdb, PrepareQueryFeatures(options, actor(), Targets(moved, moved_cameras[0])));
  for (size_t t = 0; t < a.matches.size(); ++t) EXPECT_EQ(a.matches[t].view, b.matches[t].view) << t;
}

TEST_F(RetrievalTest, CandidatesAreTheExactNearestViews) {
  RetrievalOptions options;
  options.num_candidates = 25;
  const RetrievalDatabase rdb = Prepare(options, db(), actor());
  Motion kick = BasicOnActor(actor(), "kick", 30, 20);
  const Camera camera = LookAtCamera("new", Vec3d(-2.4, 1.2, 2.0), Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, 240, 180);
  const QueryFeatures q = PrepareQueryFeatures(options, actor(), Targets(kick, camera));
  const auto candidates = FindCandidates(options, rdb, q);
  std::vector<float> d;
  for (int t = 0; t < q.num_frames(); ++t) {
    BruteForceDistances(options, rdb, q.registered[t], q.facing[t], &d);
    std::vector<int> order(d.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return d[a] < d[b] || (d[a] == d[b] && a < b); });
    std::set<int> expected(order.begin(), order.begin() + options.num_candidates);
    std::set<int> got;
    ASSERT_EQ(candidates[t].size(), static_cast<size_t>(options.num_candidates));
    for (const Candidate& c : candidates[t]) {
      got.insert(c.view);
      EXPECT_NEAR(c.distance, d[c.view], 1e-3 * (1 + d[c.view]));
      EXPECT_NEAR(c.distance, ViewDistance(options, rdb, q.registered[t], c.view, q.facing[t]), 1e-3);
    }
    // Same set up to float ties at the K-th distance.
    int common = 0;
    for (int v : got) common += expected.count(v);
    EXPECT_GE(common, options.num_candidates - 1) << t;
    for (size_t c = 1; c < candidates[t].size(); ++c) {
      EXPECT_GE(candidates[t][c - 1].visibility, candidates[t][c].visibility);
      EXPECT_EQ(candidates[t][c].rank, static_cast<int>(c) + 1);
    }
  }
}

TEST_F(RetrievalTest, VisibilityScoreEqualsABruteForceCount) {
  const RetrievalDatabase rdb = Prepare(RetrievalOptions{}, db(), actor());
  Motion kick = BasicOnActor(actor(), "kick", 30, 10);
  const QueryFeatures q = PrepareQueryFeatures(RetrievalOptions{}, actor(), Targets(kick, db().cameras[2]));
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> view(0, static_cast<int>(rdb.size()) - 1);
  for (int trial = 0; trial < 50; ++trial) {
    const int t = trial % q.num_frames();
    const int v = view(rng);
    int brute = 0, brute_face = 0;
    const uint64_t* words = rdb.views.Visibility(v);
    for (int f = 0; f < rdb.num_facets; ++f) {
      const bool in_db = (words[f >> 6] >> (f & 63)) & 1;
      const bool both = in_db && q.visible[t].Test(f);
      brute += both;
      brute_face += both && rdb.face_mask.Test(f);
    }
    EXPECT_EQ(ViewVisibility(rdb, q.visible[t], v), brute);
    EXPECT_EQ(CountCommonWords(q.visible[t].words.data(), words, rdb.face_mask.words.data(),
                               rdb.views.words_per_view),
              brute_face);
  }
}

TEST_F(RetrievalTest, ShorterMinimumLengthGivesMoreShorterSequences) {
  Motion kick = BasicOnActor(actor(), "punch_both", 30, 60);
  const Camera camera = LookAtCamera("new", Vec3d(2.8, 1.4, 1.2), Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, 240, 180);
  RetrievalOptions paper;
  RetrievalOptions short_l = paper;
  short_l.min_sequence_length = 2;
  const RetrievalDatabase rdb = Prepare(paper, db(), actor());
  const QueryFeatures q = PrepareQueryFeatures(paper, actor(), Targets(kick, camera));
  const RetrievalPlan a = Retrieve(paper, rdb, q);
  const RetrievalPlan b = Retrieve(short_l, rdb, q);
  auto mean_length = [](const RetrievalPlan& p) {
    double sum = 0;
    for (const ChosenSequence& s : p.sequences) sum += s.length();
    return p.sequences.empty() ? 0.0 : sum / p.sequences.size();
  };
  EXPECT_GT(b.sequences.size(), a.sequences.size());
  EXPECT_GE(b.NumFrames(MatchKind::kSequence), a.NumFrames(MatchKind::kSequence));
  if (!a.sequences.empty()) EXPECT_LT(mean_length(b), mean_length(a));
  for (const ChosenSequence& s : a.sequences) EXPECT_GE(s.length(), 10);
  for (const ChosenSequence& s : b.sequences) EXPECT_GE(s.length(), 2);
  // Sequences never overlap and every frame of a sequence is linked to the next database frame.
  for (const RetrievalPlan* p : {&a, &b}) {
    for (size_t s = 1; s < p->sequences.size(); ++s) EXPECT_GT(p->sequences[s].first_target, p->sequences[s - 1].last_target);
    for (const ChosenSequence& s : p->sequences) {
      for (int t = s.first_target; t < s.last_target; ++t) EXPECT_EQ(rdb.next_view[p->matches[t].view], p->matches[t + 1].view);
    }
  }
}

TEST_F(RetrievalTest, MinimumLengthBeyondTheQueryFallsBackToFrameToSequence) {
  Motion kick = BasicOnActor(actor(), "kick", 30, 30);
  RetrievalOptions options;
  options.min_sequence_length = 31;
  const RetrievalDatabase rdb = Prepare(options, db(), actor());
  const QueryFeatures q = PrepareQueryFeatures(options, actor(), Targets(kick, db().cameras[1]));
  const auto candidates = FindCandidates(options, rdb, q);
  const RetrievalPlan plan = MatchSequences(options, rdb, q, candidates);
  EXPECT_EQ(plan.NumFrames(MatchKind::kFrame), 30);
  EXPECT_TRUE(plan.sequences.empty());
  int holds = 0;
  for (int t = 0; t < 30; ++t) {
    const FrameMatch& m = plan.matches[t];
    ASSERT_GE(m.view, 0) << t;
    ASSERT_GE(m.hold_start, 0);
    ASSERT_LE(m.hold_start, t);
    EXPECT_EQ(m.view, plan.matches[m.hold_start].view);
    // A hold starts with the frame's best candidate.
    if (m.hold_start == t) {
      EXPECT_EQ(m.view, candidates[t].front().view);
      ++holds;
    }
    EXPECT_GE(plan.heads[t].view, 0);
  }
  // Holds reuse a source over several frames: fewer holds than frames.
  EXPECT_LT(holds, 30);
}

TEST_F(RetrievalTest, TransitionWindowsBlendWhereSequencesMeet) {
  // A query made of two database pieces back to back: walk 0..29, then run 20..49.
  Motion query = db().motions[0];
  query.frames.resize(30);
  const Motion& run = db().motions[1];
  query.frames.insert(query.frames.end(), run.frames.begin() + 20, run.frames.begin() + 50);
  RetrievalOptions options;
  const RetrievalDatabase rdb = Prepare(options, db(), actor());
  // Walk seen by camera 4, then run seen by camera 6: where they meet the query jumps in pose and
  // view, so neither database chain runs on past the meeting point.
  std::vector<QueryTarget> targets = Targets(query, db().cameras[4]);
  for (int t = 30; t < 60; ++t) targets[t].camera = db().cameras[6];
  const RetrievalPlan plan = Retrieve(options, rdb, PrepareQueryFeatures(options, actor(), targets));
  ASSERT_EQ(plan.sequences.size(), 2u);
  EXPECT_EQ(plan.sequences[0].last_target, 29);
  ASSERT_EQ(plan.transitions.size(), 1u);
  const Transition& tr = plan.transitions[0];
  EXPECT_EQ(tr.at, 30);
  EXPECT_EQ(tr.window_end - tr.window_begin, options.transition_window);
  float previous = -1;
  for (int t = tr.window_begin; t < tr.window_end; ++t) {
    const FrameBlend& b = plan.blends[t];
    ASSERT_EQ(b.transition, 0);
    // The partner continues the other sequence in the database.
    const float w_later = t < tr.at ? b.partner_weight : 1 - b.partner_weight;
    EXPECT_GT(w_later, previous);
    previous = w_later;
    const int expected_seq = t < tr.at ? db().sequences[1].id : db().sequences[0].id;
    EXPECT_EQ(rdb.views.sequence_ids[b.partner_view], expected_seq);
    EXPECT_EQ(rdb.views.frames[b.partner_view], t < tr.at ? 20 + (t - 30) : t);
  }
  EXPECT_EQ(plan.blends[tr.window_begin - 1].transition, -1);
  EXPECT_EQ(plan.blends[tr.window_end].transition, -1);
}

TEST(RetrievalInputTest, EmptyDatabaseIsAnError) {
  FrameViewArrays empty;
  empty.num_facets = 10;
  empty.words_per_view = 1;
  EXPECT_THROW(PrepareRetrievalDatabase(RetrievalOptions{}, empty, {}, {}, {}, "db"), InputError);
  const std::string message = testing::InputErrorMessage(
      [&] { PrepareRetrievalDatabase(RetrievalOptions{}, empty, {}, {}, {}, "db"); });
  EXPECT_NE(message.find("no frames"), std::string::npos) << message;
}

TEST(RetrievalInputTest, BadOptionsAreErrors) {
  RetrievalOptions o;
  o.num_candidates = 0;
  EXPECT_THROW(o.Check(), InputError);
  o = {};
  o.theta_vis_factor = 1.5;
  EXPECT_THROW(o.Check(), InputError);
  o = {};
  o.min_sequence_length = 0;
  EXPECT_THROW(o.Check(), InputError);
  o = {};
  o.alternates = -1;
  EXPECT_THROW(o.Check(), InputError);
  o = {};
  o.alternate_min_gap = 0;
  EXPECT_THROW(o.Check(), InputError);
}

// ---- The command on a database on disk (frames without pixels of interest: black images). ----

class RetrieveCommandTest : public RetrievalTest {
 protected:
  // Writes a tracked database of the test rig at 160x120 (black images, real retrieval data).
  static fs::path WriteDatabase(const std::string& name, bool tracked, int frames_per_sequence) {
    const fs::path folder = testing::TempDir("retrieve_cmd") / name;
    fs::remove_all(folder);
    const std::vector<Camera> cameras = TestRig(4, 160, 120);
    DatabaseCreateOptions create;
    create.cameras = cameras;
    create.actor_name = actor().name;
    create.skeleton_joint_names = actor().skeleton.joint_names;
    create.tracked = tracked;
    create.num_facets = tracked ? actor().mesh.num_faces() : 0;
    Database database = Database::Create(folder, create);
    if (tracked) SaveActorGlb(actor(), folder / kDatabaseActorFileName);
    if (frames_per_sequence == 0) return folder;
    const TestDatabase t = BuildTestDatabase(actor(), {"walk", "wave"}, cameras, frames_per_sequence);
    Database::Transaction transaction(&database);
    size_t view = 0;
    for (size_t s = 0; s < t.sequences.size(); ++s) {
      SequenceInfo info = t.sequences[s];
      info.motion_source = "builtin:" + info.name.substr(0, info.name.find('_'));
      const int id = database.FindOrAddSequence(info);
      for (int f = 0; f < info.num_frames; ++f) {
        FrameInput in;
        in.frame = f;
        if (tracked) {
          FramePose fp;
          fp.pose = t.motions[s].frames[f];
          const std::vector<Rigid3d> world = ForwardKinematics(actor().skeleton, fp.pose);
          for (int c = 0; c < kNumCanonicalJoints; ++c)
            fp.joints_in_world[c] = world[actor().canonical_joints[c]].translation().cast<float>();
          in.tracked = fp;
        }
        for (size_t c = 0; c < cameras.size(); ++c, ++view) {
          FrameViewInput v;
          v.image = cv::Mat::zeros(120, 160, CV_8UC3);
          v.mask = cv::Mat::zeros(120, 160, CV_8UC1);
          if (tracked) {
            RegisteredFrame r;
            for (int j = 0; j < kNumCanonicalJoints; ++j) r.joints[j] = Eigen::Map<const Vec3f>(t.arrays.Joints(view) + 3 * j);
            r.camera_center = Eigen::Map<const Vec3f>(t.arrays.CameraCenter(view));
            v.registered = r;
            v.visible_facets = FacetBitset(t.arrays.num_facets);
            std::copy_n(t.arrays.Visibility(view), t.arrays.words_per_view, v.visible_facets.words.begin());
          }
          in.views.push_back(std::move(v));
        }
        database.WriteFrame(id, in);
      }
      database.MarkSequenceComplete(id);
    }
    transaction.Commit();
    return folder;
  }
  static fs::path WriteMotionQuery(const fs::path& dir, const std::string& preset, const std::string& frames) {
    const fs::path bvh = dir / "kick.bvh";
    WriteBvh(bvh, MakeBasicMotion("kick", BasicMotionOptions{}));
    QueryCreateOptions o;
    o.fps = 30;
    o.width = 160;
    o.height = 120;
    o.frames = frames;
    const fs::path path = dir / ("query_" + preset + ".json");
    WriteQuery(path, CreateQuery(o, actor(), bvh, preset));
    return path;
  }
};

TEST_F(RetrieveCommandTest, WritesAPlanWithEveryFrameMatched) {
  const fs::path folder = WriteDatabase("db", true, 40);
  RetrieveCommandOptions o;
  o.database = folder;
  o.query = WriteMotionQuery(folder.parent_path(), "orbit", "0:50");
  o.output = folder.parent_path() / "plan.json";
  const Json plan = PlanToJson(RunRetrieve(o));
  // The file is the plan, and reading it gives it back unchanged.
  EXPECT_EQ(ReadJsonFile(o.output), plan);
  EXPECT_EQ(PlanToJson(ReadPlan(o.output)), plan);
  const Json& s = plan["summary"];
  EXPECT_EQ(s["frames"], 50);
  EXPECT_EQ(s["seq_to_seq_frames"].get<int>() + s["frame_to_seq_frames"].get<int>(), 50);
  for (const char* key : {"sequences", "transitions", "ms_per_frame", "stage_ms"}) EXPECT_TRUE(s.contains(key)) << key;
  for (const Json& f : plan["frames"]) {
    EXPECT_TRUE(f["match"]["db_sequence"].is_string());
    EXPECT_EQ(f["other_cameras"].size(), 3u);
    EXPECT_EQ(f["best_frame"]["other_cameras"].size(), 3u);  // min(6, other cameras)
    EXPECT_TRUE(f["head"]["camera"].is_string());
    ASSERT_EQ(f["alternates"].size(), 2u);
    for (const Json& a : f["alternates"]) {
      EXPECT_TRUE(a["db_sequence"].is_string());
      EXPECT_GE(a["rank"].get<int>(), 1);
      EXPECT_TRUE(a["V"].is_number() && a["D"].is_number());
      EXPECT_FALSE(a["db_sequence"] == f["match"]["db_sequence"] && a["frame"] == f["match"]["frame"]);
    }
  }
}

TEST_F(RetrieveCommandTest, BadInputsAreClearErrors) {
  const fs::path tracked = WriteDatabase("db_bad", true, 12);
  const fs::path dir = tracked.parent_path();
  RetrieveCommandOptions o;
  o.database = tracked;
  o.output = dir / "plan_bad.json";

  // A query whose skeleton cannot be mapped onto the actor: the missing joints are listed.
  fs::remove(o.output);
  const fs::path odd = dir / "odd.bvh";
  {
    std::ofstream f(odd);
    f << "HIERARCHY\nROOT Foo\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
         " JOINT Bar\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 10 0\n  }\n }\n}\n"
         "MOTION\nFrames: 2\nFrame Time: 0.033333\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n";
  }
  Query q;
  q.motion_file = odd;
  q.fps = 30;
  q.width = 160;
  q.height = 120;
  q.camera_path = CameraPath::Fixed(FixedPathOptions{});
  WriteQuery(dir / "odd.json", q);
  o.query = dir / "odd.json";
  const std::string unmappable = testing::InputErrorMessage([&] { RunRetrieve(o); });
  EXPECT_NE(unmappable.find("Foo, Bar"), std::string::npos) << unmappable;
  EXPECT_FALSE(fs::exists(o.output));

  // A camera path shorter than the motion: the last camera is held and the plan says so.
  o.query = WriteMotionQuery(dir, "dolly", "");
  {
    Query held = ReadQuery(o.query);
    CameraKeyframe a, b;
    b.time_s = 0.2;
    b.position_in_world = Vec3d(1, 1.5, 4);
    held.camera_path = CameraPath::FromKeyframes({a, b});
    WriteQuery(dir / "held.json", held);
  }
  o.query = dir / "held.json";
  const Plan plan = RunRetrieve(o);
  EXPECT_TRUE(plan.run.camera_path_held.value_or(false));

  // A database without tracked poses.
  o.database = WriteDatabase("db_untracked", false, 0);
  EXPECT_NE(std::string(testing::InputErrorMessage([&] { RunRetrieve(o); })).find("no tracked poses"), std::string::npos) << testing::InputErrorMessage([&] { RunRetrieve(o); });

  // An empty (tracked) database.
  o.database = WriteDatabase("db_empty", true, 0);
  EXPECT_NE(std::string(testing::InputErrorMessage([&] { RunRetrieve(o); })).find("no frames"), std::string::npos) << testing::InputErrorMessage([&] { RunRetrieve(o); });

  // A database without its actor file, and no --actor.
  o.database = tracked;
  fs::rename(tracked / kDatabaseActorFileName, dir / "moved.glb");
  EXPECT_NE(std::string(testing::InputErrorMessage([&] { RunRetrieve(o); })).find("--actor"), std::string::npos) << testing::InputErrorMessage([&] { RunRetrieve(o); });
  o.actor = dir / "moved.glb";
  EXPECT_NO_THROW(RunRetrieve(o));
}

}  // namespace
}  // namespace vbc
