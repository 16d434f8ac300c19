// Real motion capture played by real actors: retargeting properties over whole clips (bone lengths,
// feet on the floor, no exploded limbs, no candy-wrapper wrists) and preview contact sheets.
#include "vbc/pipeline/preview.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <utility>

#include "vbc/actor/actor_gltf.h"
#include "vbc/actor/sample_actor.h"
#include "vbc/motion/motion_import.h"
#include "vbc/motion/retarget.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

// ---- Data: actors and clips, each loaded once and shared by the tests.

const char* const kActors[] = {"sample", "mh-male-casual"};
const char* const kClips[] = {"Boxing_Toes", "01_01", "131_01"};

fs::path ActorFile(const std::string& actor) {
  if (actor == "sample") return SampleActorOptions{}.mesh_file;
  return testing::SharedDataDir() / "actors" / actor / "actor.glb";
}

fs::path ClipFile(const std::string& clip) {
  if (clip == "131_01") return testing::SharedDataDir() / "mocap/cmu/131_01.bvh";
  return testing::AssimpModelsDir() / "BVH" / (clip + ".bvh");
}

const Actor& GetActor(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Actor>> cache;
  auto& slot = cache[name];
  if (!slot) {
    slot = std::make_unique<Actor>(name == "sample" ? BuildSampleActor({}, nullptr) : LoadActor(ActorFile(name)));
  }
  return *slot;
}

const Motion& GetClip(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Motion>> cache;
  auto& slot = cache[name];
  if (!slot) slot = std::make_unique<Motion>(ImportMotion({}, ClipFile(name)));
  return *slot;
}

// ---- Measures.

// Twist, in degrees in [0, 180], of joint `child` relative to joint `parent` about the parent's
// bone axis (parent origin -> child origin), measured from the rest pose: the swing-twist
// decomposition of the change of child's rotation in the parent's frame. A wrist twisted past
// ~120 degrees pinches the skin into a candy wrapper under linear blend skinning.
double TwistDeg(const std::vector<Rigid3d>& rest, const std::vector<Rigid3d>& world, int parent, int child) {
  const Quatd local(Mat3d(world[parent].linear().transpose() * world[child].linear()));
  const Quatd local_rest(Mat3d(rest[parent].linear().transpose() * rest[child].linear()));
  const Quatd delta = (local * local_rest.inverse()).normalized();  // in the parent's frame
  const Vec3d axis =
      (rest[parent].linear().transpose() * (rest[child].translation() - rest[parent].translation())).normalized();
  const double along = delta.vec().dot(axis);
  return 2 * std::atan2(std::abs(along), std::abs(delta.w())) * 180 / M_PI;
}

// Unique undirected edges of the faces.
std::vector<std::pair<int, int>> MeshEdges(const Mesh& mesh) {
  std::set<std::pair<int, int>> edges;
  for (const Vec3i& t : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      edges.emplace(std::min(a, b), std::max(a, b));
    }
  }
  return {edges.begin(), edges.end()};
}

// The wrist-twist limit: real clips stay well below it (largest seen 84 degrees, Boxing_Toes), a
// 180-degree flip is far above it.
constexpr double kMaxWristTwistDeg = 120;

// What one clip does to one actor, measured over the whole clip.
struct ClipMeasures {
  int frames = 0;
  double worst_bone_error = 0;        // relative
  double lowest_foot_joint = 1e300;   // height above the joint's rest height, metres
  double lowest_vertex = 1e300;       // metres
  int lowest_vertex_frame = 0;
  uint8_t lowest_vertex_part = kNoBodyPart;
  double lowest_foot_vertex = 1e300;  // lowest vertex of the foot parts, metres
  double max_root_distance = 0;       // largest vertex distance from the root joint, metres
  double max_edge_ratio = 0;          // largest posed / rest edge length
  std::pair<uint8_t, uint8_t> max_edge_ratio_parts{kNoBodyPart, kNoBodyPart};
  double max_edge_length = 0;         // longest posed edge, metres
  double max_stretched_fraction = 0;  // largest fraction of edges longer than 3x rest in a frame
  double max_twist_deg[2] = {0, 0};   // left, right wrist
  int max_twist_frame[2] = {0, 0};
};

// Joints every frame; the mesh every `mesh_step`-th frame (skinning dominates the run time).
ClipMeasures MeasureClip(const Actor& actor, const Motion& motion, int mesh_step) {
  const Skeleton& s = actor.skeleton;
  const std::vector<Rigid3d> rest = RestWorldFromJoint(s);
  const std::vector<Vec3d> rest_p = JointPositions(rest);
  std::vector<double> bone(s.num_joints(), 0.0);
  for (int j = 1; j < s.num_joints(); ++j) bone[j] = (rest_p[j] - rest_p[s.parents[j]]).norm();
  std::vector<int> feet;
  for (const char* name : {"LeftFoot", "RightFoot", "LeftToeBase", "RightToeBase"}) feet.push_back(s.FindJoint(name));
  const int fore[2] = {s.FindJoint("LeftForeArm"), s.FindJoint("RightForeArm")};
  const int hand[2] = {s.FindJoint("LeftHand"), s.FindJoint("RightHand")};
  const std::vector<std::pair<int, int>> edges = MeshEdges(actor.mesh);
  std::vector<double> rest_edge(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    rest_edge[e] = (actor.mesh.positions[edges[e].first] - actor.mesh.positions[edges[e].second]).norm();
  }
  auto is_foot = [&](int v) {
    return actor.vertex_parts[v] == static_cast<uint8_t>(BodyPart::kLeftFoot) ||
           actor.vertex_parts[v] == static_cast<uint8_t>(BodyPart::kRightFoot);
  };

  ClipMeasures m;
  m.frames = motion.num_frames();
  std::vector<Vec3f> positions;
  for (int f = 0; f < motion.num_frames(); ++f) {
    const Pose& pose = motion.frames[f];
    const std::vector<Rigid3d> world = ForwardKinematics(s, pose);
    for (int j = 1; j < s.num_joints(); ++j) {
      const double len = (world[j].translation() - world[s.parents[j]].translation()).norm();
      m.worst_bone_error = std::max(m.worst_bone_error, std::abs(len - bone[j]) / std::max(bone[j], 1e-3));
    }
    for (int k : feet) m.lowest_foot_joint = std::min(m.lowest_foot_joint, world[k].translation().y() - rest_p[k].y());
    for (int side = 0; side < 2; ++side) {
      const double twist = TwistDeg(rest, world, fore[side], hand[side]);
      if (twist > m.max_twist_deg[side]) m.max_twist_deg[side] = twist, m.max_twist_frame[side] = f;
    }
    if (f % mesh_step != 0) continue;

    SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(s, pose), &positions, nullptr);
    const Vec3f root = world[0].translation().cast<float>();
    for (int v = 0; v < static_cast<int>(positions.size()); ++v) {
      const Vec3f& p = positions[v];
      if (p.y() < m.lowest_vertex) m.lowest_vertex = p.y(), m.lowest_vertex_frame = f, m.lowest_vertex_part = actor.vertex_parts[v];
      if (is_foot(v)) m.lowest_foot_vertex = std::min(m.lowest_foot_vertex, static_cast<double>(p.y()));
      m.max_root_distance = std::max(m.max_root_distance, static_cast<double>((p - root).norm()));
    }
    int stretched = 0;
    for (size_t e = 0; e < edges.size(); ++e) {
      const auto [a, b] = edges[e];
      const double len = (positions[a] - positions[b]).norm();
      m.max_edge_length = std::max(m.max_edge_length, len);
      if (len > 3 * rest_edge[e]) ++stretched;
      if (rest_edge[e] > 1e-5 && len / rest_edge[e] > m.max_edge_ratio) {
        m.max_edge_ratio = len / rest_edge[e];
        m.max_edge_ratio_parts = {actor.vertex_parts[a], actor.vertex_parts[b]};
      }
    }
    m.max_stretched_fraction = std::max(m.max_stretched_fraction, static_cast<double>(stretched) / edges.size());
  }
  return m;
}

std::string PartName(uint8_t part) {
  return part < kNumBodyParts ? BodyPartName(static_cast<BodyPart>(part)) : "none";
}

// ---- Retargeted clips on real actors.

class RetargetedClip : public ::testing::TestWithParam<std::tuple<const char*, const char*>> {};

TEST_P(RetargetedClip, KeepsBonesFeetLimbsAndWrists) {
  const std::string actor_name = std::get<0>(GetParam()), clip_name = std::get<1>(GetParam());
  VBC_REQUIRE_FILE(ActorFile(actor_name));
  VBC_REQUIRE_FILE(ClipFile(clip_name));
  const Actor& actor = GetActor(actor_name);
  for (const char* name : {"LeftFoot", "RightFoot", "LeftToeBase", "RightToeBase", "LeftForeArm", "LeftHand",
                           "RightForeArm", "RightHand"}) {
    ASSERT_GE(actor.skeleton.FindJoint(name), 0) << name;
  }
  const Motion motion = RetargetMotion({}, GetClip(clip_name), actor);
  ASSERT_EQ(motion.num_frames(), GetClip(clip_name).num_frames());
  ASSERT_GT(motion.num_frames(), 100);
  const ClipMeasures m = MeasureClip(actor, motion, /*mesh_step=*/3);
  const AlignedBox3 rest_box = BoundingBox(actor.mesh.positions);
  const double height = rest_box.max.y() - rest_box.min.y();
  std::printf("[ %s on %s ] %d frames: bone error %.1e, lowest foot joint %+.1e m, lowest foot vertex %+.3f m, "
              "lowest vertex %+.3f m (%s, frame %d; rest %+.4f), max vertex-root distance %.3f m (%.2f x height), "
              "edges: max stretch %.1fx (%s/%s), longest %.3f m, at most %.3f%% beyond 3x; max wrist twist L %.1f deg "
              "(frame %d) R %.1f deg (frame %d)\n",
              clip_name.c_str(), actor_name.c_str(), m.frames, m.worst_bone_error, m.lowest_foot_joint,
              m.lowest_foot_vertex, m.lowest_vertex, PartName(m.lowest_vertex_part).c_str(), m.lowest_vertex_frame,
              rest_box.min.y(), m.max_root_distance, m.max_root_distance / height, m.max_edge_ratio,
              PartName(m.max_edge_ratio_parts.first).c_str(), PartName(m.max_edge_ratio_parts.second).c_str(),
              m.max_edge_length, 100 * m.max_stretched_fraction, m.max_twist_deg[0], m.max_twist_frame[0],
              m.max_twist_deg[1], m.max_twist_frame[1]);

  // Joint rotations only: bones keep their lengths.
  EXPECT_LT(m.worst_bone_error, 1e-6);
  // The lowest foot joint of the clip touches its rest height (RetargetMotion's floor placement).
  EXPECT_NEAR(m.lowest_foot_joint, 0.0, 1e-6);
  // Feet on the floor: the soles reach y = 0 and sink at most a few centimetres where a foot
  // tilts about its joints (largest seen: 3.7 cm, 131_01 on the sample actor).
  EXPECT_NEAR(m.lowest_foot_vertex, 0.0, 0.05);
  // The rest of the body may go through the floor where the performer lies on it (no contact
  // handling: Boxing_Toes around frame 2420, hands 12-15 cm below), never metres.
  EXPECT_GT(m.lowest_vertex, -0.2);
  // No vertex flies away from the body: arms stretched overhead reach ~0.7 x height from the hips.
  EXPECT_LT(m.max_root_distance, 0.8 * height);
  // No exploded triangles. The strict "every edge at most 3x its rest length" does not hold on
  // either actor: a handful of short edges across weight seams (the armpits: top-4 truncated
  // bone-heat weights on the sample actor, an abrupt spine/arm weight step on mh-male-casual)
  // stretch up to ~10x / ~50x when the arms are raised. An exploded limb stretches many edges to
  // metres, so the bounds are: few edges beyond 3x, none beyond 40 cm.
  EXPECT_LT(m.max_stretched_fraction, 0.005);
  EXPECT_LT(m.max_edge_length, 0.4);
  // No candy-wrapper wrists.
  EXPECT_LT(m.max_twist_deg[0], kMaxWristTwistDeg);
  EXPECT_LT(m.max_twist_deg[1], kMaxWristTwistDeg);
}

INSTANTIATE_TEST_SUITE_P(RealData, RetargetedClip,
                         ::testing::Combine(::testing::ValuesIn(kActors), ::testing::ValuesIn(kClips)),
                         [](const auto& info) {
                           std::string name = std::string(std::get<0>(info.param)) + "_" + std::get<1>(info.param);
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

// The twist measure has known answers: rest 0, a pure twist its angle, a pure bend 0.
TEST(WristTwist, MeasuresTwistAboutTheForearmAxisOnly) {
  VBC_REQUIRE_FILE(ActorFile("sample"));
  const Actor& actor = GetActor("sample");
  const Skeleton& s = actor.skeleton;
  const int fore = s.FindJoint("LeftForeArm"), hand = s.FindJoint("LeftHand");
  ASSERT_EQ(s.parents[hand], fore);
  const std::vector<Rigid3d> rest = RestWorldFromJoint(s);
  const Vec3d axis_in_fore = rest[fore].linear().transpose() * (rest[hand].translation() - rest[fore].translation());
  // pose.rotations[hand] = R0^-1 * delta * R0 changes the hand's rotation in the forearm frame by delta.
  auto hand_rotated = [&](const Eigen::AngleAxisd& delta) {
    Pose pose = RestPose(s);
    const Quatd r0 = s.rest_rotations[hand];
    pose.rotations[hand] = r0.inverse() * Quatd(delta) * r0;
    return TwistDeg(rest, ForwardKinematics(s, pose), fore, hand);
  };
  EXPECT_NEAR(TwistDeg(rest, rest, fore, hand), 0.0, 1e-9);
  EXPECT_NEAR(hand_rotated(Eigen::AngleAxisd(M_PI / 2, axis_in_fore.normalized())), 90.0, 1e-6);
  const double flip = hand_rotated(Eigen::AngleAxisd(M_PI, axis_in_fore.normalized()));
  EXPECT_NEAR(flip, 180.0, 1e-6);
  EXPECT_GT(flip, kMaxWristTwistDeg);
  EXPECT_NEAR(hand_rotated(Eigen::AngleAxisd(M_PI / 3, axis_in_fore.unitOrthogonal())), 0.0, 1e-6);
}

// ---- Preview sheets.

// The part palette of preview.cc (BGR), to recognize parts in `parts` shading.
const cv::Vec3b kPartColors[kNumBodyParts] = {
    {60, 60, 220},   {80, 140, 240},  {60, 180, 60},   {40, 120, 40},  {220, 120, 40}, {240, 180, 90},
    {250, 230, 160}, {160, 60, 200},  {200, 120, 240}, {230, 190, 250}, {30, 200, 220}, {90, 230, 240},
    {170, 250, 250}, {140, 90, 30},   {190, 150, 80},  {230, 210, 160}};

// Pixels that are neither the grey floor and backdrop nor the sheet's dark background: colourful.
double ActorPixelFraction(const cv::Mat& cell) {
  int actor = 0;
  for (int y = 0; y < cell.rows; ++y) {
    for (int x = 0; x < cell.cols; ++x) {
      const cv::Vec3b c = cell.at<cv::Vec3b>(y, x);
      const int spread = std::max({c[0], c[1], c[2]}) - std::min({c[0], c[1], c[2]});
      if (spread > 20) ++actor;
    }
  }
  return static_cast<double>(actor) / cell.total();
}

// The parts whose colour (up to shading, a scale) at least `min_pixels` pixels show.
int DistinctPartColors(const cv::Mat& image, int min_pixels) {
  std::vector<int> count(kNumBodyParts, 0);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b& b = image.at<cv::Vec3b>(y, x);
      const Vec3d c(b[0], b[1], b[2]);
      int best = -1;
      double best_residual = 4.0;  // grey levels of 8-bit rounding after shading
      for (int p = 0; p < kNumBodyParts; ++p) {
        const Vec3d q(kPartColors[p][0], kPartColors[p][1], kPartColors[p][2]);
        const double scale = c.dot(q) / q.dot(q);
        if (scale < 0.3 || scale > 1.0) continue;  // shading lies in [0.38, 1.05]; clipped pixels out
        const double residual = (c - scale * q).norm();
        if (residual < best_residual) best_residual = residual, best = p;
      }
      if (best >= 0) ++count[best];
    }
  }
  return static_cast<int>(std::count_if(count.begin(), count.end(), [&](int n) { return n >= min_pixels; }));
}

TEST(PreviewSheet, SizeAndActorInEveryCell) {
  VBC_REQUIRE_FILE(ActorFile("sample"));
  VBC_REQUIRE_FILE(ClipFile("Boxing_Toes"));
  const Actor& actor = GetActor("sample");
  const Motion motion = RetargetMotion({}, GetClip("Boxing_Toes"), actor);
  PreviewOptions options;
  options.frames = "0:3000:250";  // 12 cells
  options.cell_width = 120;
  options.cell_height = 168;
  options.columns = 5;
  PreviewSummary summary;
  const cv::Mat sheet = RenderPreviewSheet(options, actor, motion, &summary);
  ASSERT_EQ(summary.cells, 12);
  EXPECT_EQ(summary.frames.front(), 0);
  EXPECT_EQ(summary.frames.back(), 2750);
  EXPECT_EQ(sheet.type(), CV_8UC3);
  EXPECT_EQ(sheet.cols, 5 * 120);
  EXPECT_EQ(sheet.rows, 3 * 168);  // ceil(12 / 5) rows
  // The summary's lowest vertex is that of the shown frames.
  double lowest = 1e300;
  std::vector<Vec3f> positions;
  for (int frame : summary.frames) {
    SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, motion.frames[frame]),
             &positions, nullptr);
    for (const Vec3f& p : positions) lowest = std::min(lowest, static_cast<double>(p.y()));
  }
  EXPECT_NEAR(summary.min_vertex_height_m, lowest, 1e-6);
  for (int c = 0; c < summary.cells; ++c) {
    const cv::Mat cell = sheet(cv::Rect((c % 5) * 120, (c / 5) * 168, 120, 168));
    EXPECT_GT(ActorPixelFraction(cell), 0.02) << "cell " << c << " (frame " << summary.frames[c] << ")";
  }
  // The unused cells of the last row stay background: no actor there.
  EXPECT_LT(ActorPixelFraction(sheet(cv::Rect(2 * 120, 2 * 168, 3 * 120, 168))), 1e-3);
}

TEST(PreviewSheet, PartsShadingShowsTheBodyParts) {
  VBC_REQUIRE_FILE(ActorFile("sample"));
  const Actor& actor = GetActor("sample");
  Motion rest;
  rest.source = "rest pose";
  rest.skeleton = actor.skeleton;
  rest.frames = {RestPose(actor.skeleton)};
  PreviewOptions options;
  options.shading = PreviewShading::kBodyParts;
  const cv::Mat sheet = RenderPreviewSheet(options, actor, rest, nullptr);
  ASSERT_EQ(sheet.cols, options.cell_width);
  ASSERT_EQ(sheet.rows, options.cell_height);
  const int parts = DistinctPartColors(sheet, 20);
  std::printf("[ parts shading ] %d of 16 part colours visible at rest\n", parts);
  EXPECT_GE(parts, 12);
  // The texture shading of the same frame does not look like the part palette.
  options.shading = PreviewShading::kTexture;
  const int texture_parts = DistinctPartColors(RenderPreviewSheet(options, actor, rest, nullptr), 20);
  std::printf("[ texture shading ] %d of 16 part colours matched\n", texture_parts);
  EXPECT_LT(texture_parts, 12);
}

}  // namespace
}  // namespace vbc
