// Tests of the sample actor's procedural outfit on the MakeHuman base mesh of Debian's
// assimp-testmodels (skipped when absent). Regions of the texture are found from the 3D rest
// pose: the UV triangles of the faces whose centroids fall in a box of the body.
#include "vbc/actor/sample_outfit.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <filesystem>
#include <functional>
#include <map>
#include <opencv2/imgproc.hpp>
#include <string>

#include "vbc/util/exception.h"
#include "vbc/util/json_io.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

std::filesystem::path HumanPath() { return testing::AssimpModelsDir() / "Collada/human.zae"; }
std::filesystem::path JointsPath() {
  return std::filesystem::path(VBC_SOURCE_DATA_DIR) / "sample_actor/joints.json";
}

// Mesh 0 of human.zae ('human-baseMesh'; mesh 1, the eyes, is ignored). Assimp's v runs up:
// ours runs down.
Mesh LoadBaseMesh() {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(HumanPath().string(),
                                           aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  EXPECT_NE(scene, nullptr) << importer.GetErrorString();
  Mesh mesh;
  if (scene == nullptr || scene->mNumMeshes == 0) return mesh;
  const aiMesh* m = scene->mMeshes[0];
  for (unsigned i = 0; i < m->mNumVertices; ++i) {
    mesh.positions.emplace_back(m->mVertices[i].x, m->mVertices[i].y, m->mVertices[i].z);
    mesh.uvs.emplace_back(m->mTextureCoords[0][i].x, 1.0f - m->mTextureCoords[0][i].y);
  }
  for (unsigned f = 0; f < m->mNumFaces; ++f) {
    const aiFace& face = m->mFaces[f];
    if (face.mNumIndices == 3)
      mesh.faces.emplace_back(face.mIndices[0], face.mIndices[1], face.mIndices[2]);
  }
  mesh.weld = WeldByPosition(mesh.positions);
  mesh.normals = ComputeVertexNormals(mesh.positions, mesh.faces, mesh.weld);
  return mesh;
}

std::map<std::string, Vec3d> LoadJointHeads() {
  const Json json = ReadJsonFile(JointsPath());
  std::map<std::string, Vec3d> heads;
  for (const Json& joint : json.at("joints")) {
    const auto& h = joint.at("head");
    heads[joint.at("name").get<std::string>()] = Vec3d(h[0], h[1], h[2]);
  }
  return heads;
}

struct Sample {
  Mesh mesh;
  std::map<std::string, Vec3d> joints;
};

// Loaded once for all tests.
const Sample& TheSample() {
  static const Sample sample{LoadBaseMesh(), LoadJointHeads()};
  return sample;
}

#define REQUIRE_SAMPLE()                        \
  do {                                          \
    VBC_REQUIRE_FILE(HumanPath());              \
    VBC_REQUIRE_FILE(JointsPath());             \
    ASSERT_GT(TheSample().mesh.num_faces(), 0); \
  } while (0)

// The default texture (2048^2), painted once.
const cv::Mat& DefaultTexture() {
  static const cv::Mat texture = PaintSampleOutfit({}, TheSample().mesh, TheSample().joints);
  return texture;
}

// Texels of the faces whose centroid and face normal pass `keep`, shrunk by `erode` texels.
cv::Mat1b RegionMask(const Mesh& mesh, int size,
                     const std::function<bool(const Vec3f& centroid, const Vec3f& normal)>& keep,
                     int erode = 0) {
  cv::Mat1b mask(size, size, uint8_t{0});
  for (const Vec3i& f : mesh.faces) {
    const Vec3f& a = mesh.positions[f[0]];
    const Vec3f& b = mesh.positions[f[1]];
    const Vec3f& c = mesh.positions[f[2]];
    if (!keep((a + b + c) / 3.0f, (b - a).cross(c - a).normalized())) continue;
    // Texel (c, r) has its centre at uv ((c + 0.5) / size, (r + 0.5) / size); 4 fractional bits.
    cv::Point pts[3];
    for (int k = 0; k < 3; ++k) {
      pts[k] = cv::Point(static_cast<int>(std::lround((mesh.uvs[f[k]].x() * size - 0.5) * 16)),
                         static_cast<int>(std::lround((mesh.uvs[f[k]].y() * size - 0.5) * 16)));
    }
    cv::fillConvexPoly(mask, pts, 3, cv::Scalar(255), cv::LINE_8, 4);
  }
  if (erode > 0) {
    cv::erode(mask, mask,
              cv::getStructuringElement(cv::MORPH_RECT, {2 * erode + 1, 2 * erode + 1}));
  }
  return mask;
}

bool Near(const cv::Vec3b& a, const cv::Vec3b& b, double tolerance) {
  return cv::norm(cv::Vec3d(a) - cv::Vec3d(b)) < tolerance;
}

// Fraction of the mask's texels within `tolerance` (BGR distance) of `color`.
double FractionNear(const cv::Mat3b& texture, const cv::Mat1b& mask, const cv::Vec3b& color,
                    double tolerance) {
  int inside = 0, near = 0;
  for (int r = 0; r < texture.rows; ++r) {
    for (int c = 0; c < texture.cols; ++c) {
      if (!mask(r, c)) continue;
      ++inside;
      near += Near(texture(r, c), color, tolerance);
    }
  }
  return inside == 0 ? 0.0 : static_cast<double>(near) / inside;
}

double LaplacianVariance(const cv::Mat& texture, const cv::Mat1b& mask) {
  cv::Mat gray, laplacian;
  cv::cvtColor(texture, gray, cv::COLOR_BGR2GRAY);
  cv::Laplacian(gray, laplacian, CV_32F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(laplacian, mean, stddev, mask);
  return stddev[0] * stddev[0];
}

TEST(SampleOutfit, TextureSizeTypeAndBlackBackground) {
  REQUIRE_SAMPLE();
  OutfitOptions options;
  options.texture_size = 512;
  const cv::Mat texture = PaintSampleOutfit(options, TheSample().mesh, TheSample().joints);
  EXPECT_EQ(texture.rows, 512);
  EXPECT_EQ(texture.cols, 512);
  EXPECT_EQ(texture.type(), CV_8UC3);
  // The UV layout leaves the corners and the gaps between islands empty.
  EXPECT_EQ(texture.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
  cv::Mat gray;
  cv::cvtColor(texture, gray, cv::COLOR_BGR2GRAY);
  const double covered = cv::countNonZero(gray) / (512.0 * 512.0);
  EXPECT_GT(covered, 0.4);
  EXPECT_LT(covered, 0.9);
}

TEST(SampleOutfit, PaddingCoversEveryTriangleAndItsBorder) {
  REQUIRE_SAMPLE();
  OutfitOptions options;
  options.texture_size = 512;
  const cv::Mat3b texture = PaintSampleOutfit(options, TheSample().mesh, TheSample().joints);
  // Every texel a triangle touches, and its 4-neighbours, must be painted: none of them black.
  const cv::Mat1b covered =
      RegionMask(TheSample().mesh, 512, [](const Vec3f&, const Vec3f&) { return true; });
  cv::Mat1b grown;
  cv::dilate(covered, grown, cv::getStructuringElement(cv::MORPH_CROSS, {3, 3}));
  int black = 0;
  for (int r = 0; r < 512; ++r) {
    for (int c = 0; c < 512; ++c) black += grown(r, c) && texture(r, c) == cv::Vec3b(0, 0, 0);
  }
  EXPECT_EQ(black, 0);
}

TEST(SampleOutfit, ChestShowsShirtColourAndContrastingLettering) {
  REQUIRE_SAMPLE();
  const OutfitOptions options;
  const cv::Mat3b texture = DefaultTexture();
  const Mesh& mesh = TheSample().mesh;
  // Front of the chest where the lettering sits (between 1.17 and 1.24 m, centred on x = 0).
  const cv::Mat1b lettering =
      RegionMask(mesh, options.texture_size, [](const Vec3f& p, const Vec3f& n) {
        return std::abs(p.x()) < 0.09f && p.y() > 1.17f && p.y() < 1.24f && p.z() > 0.05f &&
               n.z() > 0.5f;
      });
  ASSERT_GT(cv::countNonZero(lettering), 500);
  const double shirt = FractionNear(texture, lettering, options.shirt_color, 60);
  const double letters = FractionNear(texture, lettering, options.lettering_color, 60);
  EXPECT_GT(shirt, 0.6);
  EXPECT_GT(letters, 0.08);
  EXPECT_LT(letters, 0.5);
  // The lettering contrasts with the shirt: far apart in colour.
  EXPECT_GT(cv::norm(cv::Vec3d(options.shirt_color) - cv::Vec3d(options.lettering_color)), 150);
  // Plain front below the print: shirt-coloured and red-dominant.
  const cv::Mat1b plain = RegionMask(
      mesh, options.texture_size,
      [](const Vec3f& p, const Vec3f& n) {
        return std::abs(p.x()) < 0.09f && p.y() > 1.03f && p.y() < 1.12f && p.z() > 0.05f &&
               n.z() > 0.5f;
      },
      2);
  ASSERT_GT(cv::countNonZero(plain), 500);
  EXPECT_GT(FractionNear(texture, plain, options.shirt_color, 60), 0.95);
  const cv::Scalar mean = cv::mean(texture, plain);
  EXPECT_GT(mean[2], mean[1] + 100);
  EXPECT_GT(mean[2], mean[0] + 100);
}

TEST(SampleOutfit, JeansAreBlueWithFineDetail) {
  REQUIRE_SAMPLE();
  const OutfitOptions options;
  const cv::Mat3b texture = DefaultTexture();
  const Mesh& mesh = TheSample().mesh;
  // Front of both thighs, away from seams.
  const cv::Mat1b thighs = RegionMask(
      mesh, options.texture_size,
      [](const Vec3f& p, const Vec3f& n) {
        return std::abs(p.x()) > 0.08f && std::abs(p.x()) < 0.15f && p.y() > 0.55f &&
               p.y() < 0.75f && n.z() > 0.7f;
      },
      3);
  ASSERT_GT(cv::countNonZero(thighs), 1000);
  const cv::Scalar mean = cv::mean(texture, thighs);
  EXPECT_GT(mean[0], mean[2] + 40);  // blue over red
  EXPECT_GT(mean[0], mean[1] + 20);  // blue over green
  // High-frequency twill: the Laplacian varies far more than on the plain shirt.
  const cv::Mat1b shirt = RegionMask(
      mesh, options.texture_size,
      [](const Vec3f& p, const Vec3f& n) {
        return std::abs(p.x()) < 0.09f && p.y() > 1.03f && p.y() < 1.12f && n.z() > 0.5f;
      },
      3);
  const double jeans_detail = LaplacianVariance(texture, thighs);
  const double shirt_detail = LaplacianVariance(texture, shirt);
  EXPECT_GT(jeans_detail, 1000.0);
  EXPECT_GT(jeans_detail, 20.0 * shirt_detail);
}

TEST(SampleOutfit, ShoesAreDarkAndHairIsDark) {
  REQUIRE_SAMPLE();
  const OutfitOptions options;
  const cv::Mat3b texture = DefaultTexture();
  const Mesh& mesh = TheSample().mesh;
  // Sides and heels of the shoes between the sole band and the collar (laces and stripes aside).
  const cv::Mat1b shoes =
      RegionMask(mesh, options.texture_size, [](const Vec3f& p, const Vec3f& n) {
        return p.y() > 0.03f && p.y() < 0.09f && n.y() < 0.3f;
      });
  ASSERT_GT(cv::countNonZero(shoes), 500);
  cv::Mat gray;
  cv::cvtColor(texture, gray, cv::COLOR_BGR2GRAY);
  cv::Mat1b dark = (gray < 80) & shoes;
  EXPECT_GT(cv::countNonZero(dark), 0.6 * cv::countNonZero(shoes));
  // Top of the head: hair.
  const cv::Mat1b crown =
      RegionMask(mesh, options.texture_size,
                 [](const Vec3f& p, const Vec3f& n) { return p.y() > 1.64f && n.y() > 0.5f; });
  ASSERT_GT(cv::countNonZero(crown), 200);
  EXPECT_LT(cv::mean(gray, crown)[0], 80);
}

TEST(SampleOutfit, DeterministicForASeed) {
  REQUIRE_SAMPLE();
  OutfitOptions options;
  options.texture_size = 512;
  const cv::Mat a = PaintSampleOutfit(options, TheSample().mesh, TheSample().joints);
  const cv::Mat b = PaintSampleOutfit(options, TheSample().mesh, TheSample().joints);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  options.seed += 1;
  const cv::Mat c = PaintSampleOutfit(options, TheSample().mesh, TheSample().joints);
  // A new seed changes the noise everywhere: most painted texels differ.
  int painted = 0, changed = 0;
  for (int r = 0; r < a.rows; ++r) {
    for (int col = 0; col < a.cols; ++col) {
      const cv::Vec3b pa = a.at<cv::Vec3b>(r, col), pc = c.at<cv::Vec3b>(r, col);
      if (pa == cv::Vec3b(0, 0, 0)) continue;
      ++painted;
      changed += pa != pc;
    }
  }
  EXPECT_GT(changed, painted / 2);
}

TEST(SampleOutfit, RejectsBadInput) {
  REQUIRE_SAMPLE();
  OutfitOptions options;
  options.texture_size = 10;
  EXPECT_THROW(options.Check(), InputError);
  options = {};
  options.sleeve_fraction = 2;
  EXPECT_THROW(options.Check(), InputError);
  std::map<std::string, Vec3d> joints = TheSample().joints;
  joints.erase("LeftFoot");
  options = {};
  options.texture_size = 64;
  try {
    PaintSampleOutfit(options, TheSample().mesh, joints);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("LeftFoot"), std::string::npos) << e.what();
  }
  Mesh no_uvs = TheSample().mesh;
  no_uvs.uvs.clear();
  EXPECT_THROW(PaintSampleOutfit(options, no_uvs, TheSample().joints), InputError);
}

}  // namespace
}  // namespace vbc
