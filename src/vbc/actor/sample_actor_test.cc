#include "vbc/actor/sample_actor.h"

#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <set>
#include <opencv2/core.hpp>

#include "vbc/actor/actor_gltf.h"
#include "vbc/actor/actor_test_util.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

const fs::path kSampleMesh = SampleActorOptions{}.mesh_file;

// Left/right part pairs of the 16 body parts.
const std::pair<BodyPart, BodyPart> kMirrorParts[] = {
    {BodyPart::kLeftUpperArm, BodyPart::kRightUpperArm}, {BodyPart::kLeftForearm, BodyPart::kRightForearm},
    {BodyPart::kLeftHand, BodyPart::kRightHand},         {BodyPart::kLeftThigh, BodyPart::kRightThigh},
    {BodyPart::kLeftShin, BodyPart::kRightShin},         {BodyPart::kLeftFoot, BodyPart::kRightFoot}};

// The sample actor is built once per suite: bone heat on the ~15k-vertex mesh takes ~1.5 s.
class SampleActorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::exists(kSampleMesh)) return;
    actor_ = std::make_unique<Actor>(BuildSampleActor({}, &summary_));
  }
  static void TearDownTestSuite() { actor_.reset(); }

  void SetUp() override {
    VBC_REQUIRE_FILE(kSampleMesh);
    ASSERT_NE(actor_, nullptr);
  }

  static int Joint(const std::string& name) {
    const int j = actor_->skeleton.FindJoint(name);
    EXPECT_GE(j, 0) << name;
    return j;
  }

  // The vertex nearest to a point.
  static int NearestVertex(const Vec3d& point) {
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int v = 0; v < actor_->mesh.num_vertices(); ++v) {
      const double d = (actor_->mesh.positions[v].cast<double>() - point).squaredNorm();
      if (d < best_d) best_d = d, best = v;
    }
    return best;
  }

  // Total weight vertex v gives to joints whose body part is in `parts`.
  static double WeightOnParts(int v, const std::vector<BodyPart>& parts) {
    const std::vector<uint8_t> joint_parts = JointBodyParts(actor_->skeleton, actor_->canonical_joints);
    double sum = 0;
    for (int k = 0; k < kMaxInfluences; ++k) {
      const uint8_t p = joint_parts[actor_->weights.joints[v][k]];
      for (BodyPart q : parts) {
        if (p == static_cast<uint8_t>(q)) sum += actor_->weights.weights[v][k];
      }
    }
    return sum;
  }

  static std::unique_ptr<Actor> actor_;
  static ActorBuildSummary summary_;
};

std::unique_ptr<Actor> SampleActorTest::actor_;
ActorBuildSummary SampleActorTest::summary_;

TEST_F(SampleActorTest, MeshSkeletonAndCanonicalJoints) {
  const Actor& a = *actor_;
  EXPECT_GE(a.mesh.num_vertices(), 5000);
  EXPECT_EQ(a.weights.num_vertices(), a.mesh.num_vertices());
  EXPECT_EQ(a.joint_convention, "cmu_mb");
  for (int c = 0; c < kNumCanonicalJoints; ++c) {
    const int j = a.canonical_joints[c];
    ASSERT_GE(j, 0) << CanonicalJointName(static_cast<CanonicalJoint>(c));
    ASSERT_LT(j, a.skeleton.num_joints());
    EXPECT_EQ(a.skeleton.joint_names[j], CanonicalJointHubName(static_cast<CanonicalJoint>(c)));
  }
  // Rest feet on the floor (the actor convention).
  EXPECT_NEAR(BoundingBox(a.mesh.positions).min.y(), 0.0, 0.01);
}

TEST_F(SampleActorTest, WeightsArePartitionOfUnity) {
  EXPECT_LE(actor_->weights.MaxWeightSumError(), 1e-5);
  for (int v = 0; v < actor_->weights.num_vertices(); ++v) {
    for (int k = 0; k < kMaxInfluences; ++k) {
      ASSERT_GE(actor_->weights.weights[v][k], 0.f) << "vertex " << v;
      ASSERT_LT(actor_->weights.joints[v][k], actor_->skeleton.num_joints()) << "vertex " << v;
    }
  }
}

TEST_F(SampleActorTest, EveryVertexInOneOfSixteenPartsAndAllPartsUsed) {
  ASSERT_EQ(actor_->vertex_parts.size(), static_cast<size_t>(actor_->mesh.num_vertices()));
  std::vector<int> count(kNumBodyParts, 0);
  for (uint8_t p : actor_->vertex_parts) {
    ASSERT_LT(p, kNumBodyParts);
    ++count[p];
  }
  for (int p = 0; p < kNumBodyParts; ++p) EXPECT_GT(count[p], 0) << BodyPartName(static_cast<BodyPart>(p));
  // The MakeHuman base mesh is left/right symmetric, so mirrored parts are about the same size.
  for (const auto& [left, right] : kMirrorParts) {
    const int l = count[static_cast<int>(left)], r = count[static_cast<int>(right)];
    EXPECT_LE(std::abs(l - r), 0.1 * std::max(l, r)) << BodyPartName(left) << " " << l << " vs " << BodyPartName(right) << " " << r;
  }
}

TEST_F(SampleActorTest, BoneHeatWeightsStayLocal) {
  const std::vector<Vec3d> rest = JointPositions(RestWorldFromJoint(actor_->skeleton));
  const std::vector<BodyPart> right_leg = {BodyPart::kRightThigh, BodyPart::kRightShin, BodyPart::kRightFoot};
  const std::vector<BodyPart> arms = {BodyPart::kLeftUpperArm, BodyPart::kLeftForearm, BodyPart::kLeftHand,
                                      BodyPart::kRightUpperArm, BodyPart::kRightForearm, BodyPart::kRightHand};
  // A vertex at the left wrist gives (almost) nothing to the right leg.
  const int wrist = NearestVertex(rest[Joint("LeftHand")]);
  EXPECT_LT(WeightOnParts(wrist, right_leg), 0.01) << "vertex " << wrist;
  // A vertex at mid left shin gives nothing to the arms.
  const int shin = NearestVertex(0.5 * (rest[Joint("LeftLeg")] + rest[Joint("LeftFoot")]));
  EXPECT_LT(WeightOnParts(shin, arms), 1e-3) << "vertex " << shin;
  EXPECT_EQ(actor_->vertex_parts[shin], static_cast<uint8_t>(BodyPart::kLeftShin));
}

TEST_F(SampleActorTest, FaceFacetsAreOnTheFrontOfTheHead) {
  const Actor& a = *actor_;
  ASSERT_FALSE(a.face_faces.empty());
  ASSERT_GT(a.head_faces.size(), a.face_faces.size());
  const Vec3d head = JointPositions(RestWorldFromJoint(a.skeleton))[Joint("Head")];
  const std::set<int> head_set(a.head_faces.begin(), a.head_faces.end());
  for (int f : a.face_faces) {
    ASSERT_TRUE(head_set.count(f)) << "face facet " << f << " is not a head facet";
    const Vec3i& t = a.mesh.faces[f];
    const Vec3f centroid = (a.mesh.positions[t[0]] + a.mesh.positions[t[1]] + a.mesh.positions[t[2]]) / 3.f;
    EXPECT_GT(centroid.z(), head.z()) << "face facet " << f;  // actors face +Z
    EXPECT_EQ(a.face_parts[f], static_cast<uint8_t>(BodyPart::kHead));
  }
}

TEST_F(SampleActorTest, OutfitAndEyeTextures) {
  int outfits = 0, others = 0;
  for (const Material& m : actor_->mesh.materials) {
    if (m.texture.empty()) continue;
    if (m.name == "vbc_sample_outfit") {
      ++outfits;
      EXPECT_EQ(m.texture.cols, 2048);
      EXPECT_EQ(m.texture.rows, 2048);
      EXPECT_EQ(m.texture.type(), CV_8UC3);
      // Painted, not blank.
      cv::Scalar mean, stddev;
      cv::meanStdDev(m.texture, mean, stddev);
      EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 10.0);
    } else {
      ++others;  // the eyes' own texture from the asset
    }
  }
  EXPECT_EQ(outfits, 1);
  EXPECT_GE(others, 1);
}

TEST_F(SampleActorTest, GlbRoundTripsExactly) {
  const Actor& a = *actor_;
  const fs::path path = testing::TempDir("sample_actor") / "sample.glb";
  SaveActorGlb(a, path);
  ASSERT_TRUE(IsVbcActorFile(path));
  testing::ExpectSameActor(a, LoadActorGlb(path));
}

TEST_F(SampleActorTest, BuildIsDeterministic) {
  testing::ExpectSameActor(*actor_, BuildSampleActor({}, nullptr));
}

}  // namespace
}  // namespace vbc
