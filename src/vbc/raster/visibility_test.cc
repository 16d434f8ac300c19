#include "vbc/raster/visibility.h"

#include <gtest/gtest.h>

#include <random>

#include "vbc/raster/procedural_mesh.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

TEST(FacetBitsetTest, SetTestCount) {
  FacetBitset set(130);
  EXPECT_EQ(set.words.size(), 3u);
  EXPECT_EQ(set.Count(), 0);
  for (int f : {0, 63, 64, 129}) set.Set(f);
  EXPECT_TRUE(set.Test(63));
  EXPECT_FALSE(set.Test(62));
  EXPECT_EQ(set.Count(), 4);
  set.Reset(63);
  EXPECT_EQ(set.ToList(), (std::vector<int>{0, 64, 129}));
  EXPECT_EQ(FacetBitsetFromList(130, {5, 7}).ToList(), (std::vector<int>{5, 7}));
  EXPECT_THROW(FacetBitsetFromList(130, {130}), InputError);
  EXPECT_THROW(CountCommon(FacetBitset(10), FacetBitset(11)), InputError);
}

// Random cameras on a sphere around the procedural body, looking at it.
Camera RandomView(std::mt19937* rng, int index) {
  std::uniform_real_distribution<double> angle(0, 2 * M_PI), height(0.3, 2.0), dist(2.0, 4.0);
  const double a = angle(*rng), r = dist(*rng);
  return LookAtCamera("view" + std::to_string(index), Vec3d(r * std::sin(a), height(*rng),
                                                            r * std::cos(a)),
                      Vec3d(0, 0.9, 0), Vec3d(0, 1, 0), 40, 320, 240);
}

// V from two renders equals a brute-force count over faces, with and without a mask.
TEST(VisibilityTest, CountCommonMatchesBruteForce) {
  const LabeledMesh body = MakeProceduralBody(12, 12);
  const int num_facets = static_cast<int>(body.faces.size());
  std::mt19937 rng(3);
  // Mask: the head facets (label 0).
  std::vector<int> head;
  for (int f = 0; f < num_facets; ++f) {
    if (body.face_labels[f] == 0) head.push_back(f);
  }
  const FacetBitset head_mask = FacetBitsetFromList(num_facets, head);
  for (int trial = 0; trial < 6; ++trial) {
    for (int min_pixels : {1, 3}) {
      RasterBuffers render[2];
      FacetBitset visible[2];
      std::vector<int> pixels[2];
      VisibilityOptions options;
      options.min_pixels = min_pixels;
      for (int v = 0; v < 2; ++v) {
        Rasterize(RasterOptions(), RandomView(&rng, v), body.positions, body.faces,
                  body.face_labels, &render[v]);
        ComputeVisibleFacets(options, render[v], num_facets, &visible[v]);
        pixels[v].assign(num_facets, 0);
        for (int32_t f : render[v].face_id) {
          if (f >= 0) ++pixels[v][f];
        }
      }
      int expected = 0, expected_head = 0, expected_count0 = 0;
      for (int f = 0; f < num_facets; ++f) {
        const bool a = pixels[0][f] >= min_pixels, b = pixels[1][f] >= min_pixels;
        EXPECT_EQ(visible[0].Test(f), a);
        expected_count0 += a;
        expected += a && b;
        expected_head += a && b && body.face_labels[f] == 0;
      }
      EXPECT_EQ(visible[0].Count(), expected_count0);
      EXPECT_EQ(CountCommon(visible[0], visible[1]), expected);
      EXPECT_EQ(CountCommon(visible[0], visible[1], head_mask), expected_head);
      EXPECT_EQ(CountCommon(visible[0], visible[0]), visible[0].Count());
      EXPECT_GT(expected_count0, 50);
    }
  }
}

TEST(VisibilityTest, RejectsBadInput) {
  RasterBuffers buffers;
  buffers.face_id = {-1, 4};
  FacetBitset visible;
  EXPECT_THROW(ComputeVisibleFacets(VisibilityOptions(), buffers, 4, &visible), InputError);
  VisibilityOptions options;
  options.min_pixels = 0;
  EXPECT_THROW(ComputeVisibleFacets(options, buffers, 5, &visible), InputError);
}

}  // namespace
}  // namespace vbc
