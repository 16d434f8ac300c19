#include "vbc/raster/rasterizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vbc/raster/procedural_mesh.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

// Camera at the world origin looking down +Z (camera frame = world frame).
Camera IdentityCamera(int width, int height, double f, double cx, double cy) {
  Camera camera;
  camera.name = "test";
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = f;
  camera.cx = cx;
  camera.cy = cy;
  return camera;
}

// World point seen at pixel (u, v) and camera depth z by an identity-pose camera.
Vec3f PointAtPixel(const Camera& camera, double u, double v, double z) {
  return Vec3f(static_cast<float>((u - camera.cx) / camera.fx * z),
               static_cast<float>((v - camera.cy) / camera.fy * z), static_cast<float>(z));
}

int CountCovered(const RasterBuffers& buffers) {
  int count = 0;
  for (int32_t f : buffers.face_id) count += f >= 0;
  return count;
}

TEST(RasterizerTest, SphereDepthMatchesAnalytic) {
  const Camera camera = IdentityCamera(320, 240, 300, 159.5, 119.5);
  const Vec3d center(0.1, -0.05, 3.0);
  const double radius = 0.5;
  LabeledMesh mesh;
  AppendEllipsoid(center.cast<float>(), Vec3f::Constant(radius), Vec3f::UnitY(), 128, 256, 0,
                  &mesh);
  RasterBuffers buffers;
  Rasterize(RasterOptions(), camera, mesh.positions, mesh.faces, mesh.face_labels, &buffers);

  int compared = 0, silhouette_mismatch = 0;
  double max_error = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      // Exact ray-sphere intersection |t d - c|^2 = r^2 with d = ((x-cx)/f, (y-cy)/f, 1).
      const Vec3d d((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy, 1.0);
      const double a = d.squaredNorm(), b = -2 * d.dot(center);
      const double c = center.squaredNorm() - radius * radius;
      const double disc = b * b - 4 * a * c;
      const bool hit = disc >= 0;
      const int32_t face = buffers.face_id[buffers.Index(x, y)];
      if (hit != (face >= 0)) {
        // Only at the rim: the ray passes within a pixel of the silhouette.
        const double miss_distance = std::sqrt(std::abs(disc)) / (2 * a) * camera.fx / center.z();
        EXPECT_LT(miss_distance, 2.0) << "pixel " << x << "," << y;
        ++silhouette_mismatch;
        continue;
      }
      if (!hit) continue;
      const double t = (-b - std::sqrt(disc)) / (2 * a);  // camera z since d.z = 1
      max_error = std::max(max_error, std::abs(buffers.depth[buffers.Index(x, y)] - t));
      ++compared;
    }
  }
  EXPECT_GT(compared, 8000);
  EXPECT_LT(silhouette_mismatch, 0.05 * compared);
  // 128 x 256 facets: chord sagitta r (1 - cos(pi / 128)) ~ 3e-4 r; allow 0.5% of r.
  EXPECT_LT(max_error, 0.005 * radius);
}

// Two triangles per square with corners on pixel centres: exactly the pixels [x0, x1) x [y0, y1)
// are covered (top-left rule), each by exactly one triangle.
TEST(RasterizerTest, SquareCoversExactPixelsOnce) {
  const Camera camera = IdentityCamera(40, 30, 50, 20, 15);
  const int x0 = 7, x1 = 19, y0 = 5, y1 = 22;
  const std::vector<Vec3f> positions = {
      PointAtPixel(camera, x0, y0, 2.0), PointAtPixel(camera, x1, y0, 2.0),
      PointAtPixel(camera, x1, y1, 2.0), PointAtPixel(camera, x0, y1, 2.0)};
  for (int diagonal = 0; diagonal < 2; ++diagonal) {
    for (int reversed = 0; reversed < 2; ++reversed) {
      std::vector<Vec3i> faces = diagonal == 0
                                     ? std::vector<Vec3i>{{0, 1, 2}, {0, 2, 3}}
                                     : std::vector<Vec3i>{{0, 1, 3}, {1, 2, 3}};
      if (reversed) {
        for (Vec3i& f : faces) std::swap(f[1], f[2]);
      }
      // Each triangle alone; the counts per pixel must sum to exactly one inside the square.
      std::vector<int> cover_count(camera.width * camera.height, 0);
      for (const Vec3i& face : faces) {
        RasterBuffers buffers;
        Rasterize(RasterOptions(), camera, positions, {face}, {}, &buffers);
        for (size_t i = 0; i < cover_count.size(); ++i) cover_count[i] += buffers.face_id[i] >= 0;
      }
      for (int y = 0; y < camera.height; ++y) {
        for (int x = 0; x < camera.width; ++x) {
          const int expected = (x >= x0 && x < x1 && y >= y0 && y < y1) ? 1 : 0;
          ASSERT_EQ(cover_count[y * camera.width + x], expected)
              << "pixel " << x << "," << y << " diagonal " << diagonal << " reversed "
              << reversed;
        }
      }
      RasterBuffers both;
      Rasterize(RasterOptions(), camera, positions, faces, {}, &both);
      EXPECT_EQ(CountCovered(both), (x1 - x0) * (y1 - y0));
    }
  }
}

// A jittered planar grid of many triangles (vertices anywhere, some exactly on pixel centres)
// never leaves a gap or covers a pixel twice.
TEST(RasterizerTest, SharedEdgesAreWatertight) {
  const Camera camera = IdentityCamera(64, 48, 60, 31.5, 23.5);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-1.7, 1.7);
  const int n = 9;
  std::vector<Vec3f> positions;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const bool border = i == 0 || j == 0 || i == n || j == n;
      const bool on_centre = (i + j) % 3 == 0;  // some vertices exactly on pixel centres
      double u = 6 + 5.5 * i, v = 4 + 4.25 * j;
      if (!border) {
        u += jitter(rng);
        v += jitter(rng);
        if (on_centre) u = std::round(u), v = std::round(v);
      }
      positions.push_back(PointAtPixel(camera, u, v, 1.5 + 0.01 * i));
    }
  }
  std::vector<Vec3i> faces;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      if ((i + j) % 2) {
        faces.emplace_back(a, b, d);
        faces.emplace_back(a, d, c);
      } else {
        faces.emplace_back(a, b, c);
        faces.emplace_back(b, d, c);
      }
    }
  }
  std::vector<int> cover_count(camera.width * camera.height, 0);
  for (const Vec3i& face : faces) {
    RasterBuffers buffers;
    Rasterize(RasterOptions(), camera, positions, {face}, {}, &buffers);
    for (size_t i = 0; i < cover_count.size(); ++i) cover_count[i] += buffers.face_id[i] >= 0;
  }
  // Inside the grid's outer rectangle [6, 55.5) x [4, 42.25): exactly once; outside: never.
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const int expected = (x >= 6 && x < 55.5 && y >= 4 && y < 42.25) ? 1 : 0;
      ASSERT_EQ(cover_count[y * camera.width + x], expected) << "pixel " << x << "," << y;
    }
  }
}

// Reconstructing the 3D point from the barycentrics lands on the pixel's ray at the rendered depth.
TEST(RasterizerTest, BarycentricsArePerspectiveCorrect) {
  Camera camera = LookAtCamera("tilted", Vec3d(0.3, -0.2, -1.0), Vec3d(0, 0, 2), Vec3d(0, -1, 0),
                               60, 160, 120);
  // A strongly slanted triangle spanning depths ~1.5 .. 6 m.
  const std::vector<Vec3f> positions = {{-1.5f, -1.0f, 0.8f}, {1.5f, -0.8f, 1.0f},
                                        {0.2f, 1.2f, 6.0f}};
  const std::vector<Vec3i> faces = {{0, 1, 2}};
  RasterOptions options;
  options.compute_barycentrics = true;
  for (int s : {1, 3}) {
    options.supersample = s;
    RasterBuffers buffers;
    Rasterize(options, camera, positions, faces, {}, &buffers);
    const Vec3d a = positions[0].cast<double>(), b = positions[1].cast<double>();
    const Vec3d c = positions[2].cast<double>();
    const Vec3d normal = (b - a).cross(c - a);
    int checked = 0;
    for (int y = 0; y < camera.height; ++y) {
      for (int x = 0; x < camera.width; ++x) {
        const int i = buffers.Index(x, y);
        if (buffers.face_id[i] < 0) continue;
        const Vec2f bary = buffers.barycentrics[i];
        EXPECT_GE(bary.x(), -1e-4f);
        EXPECT_GE(bary.y(), -1e-4f);
        EXPECT_LE(bary.x() + bary.y(), 1 + 1e-4f);
        const Vec3d point = (1.0 - bary.x() - bary.y()) * a + bary.x() * b + bary.y() * c;
        const Vec3d point_in_cam = camera.cam_from_world * point;
        EXPECT_NEAR(point_in_cam.z(), buffers.depth[i], 1e-4 * buffers.depth[i]);
        if (s == 1) {
          // The pixel centre's ray meets the plane at the same point.
          const Vec3d origin = camera.CenterInWorld();
          const Vec3d dir = camera.UnprojectDirection(Vec2d(x, y));
          const double t = normal.dot(a - origin) / normal.dot(dir);
          EXPECT_LT((origin + t * dir - point).norm(), 1e-4 * t) << x << "," << y;
        }
        ++checked;
      }
    }
    EXPECT_GT(checked, 1000);
  }
}

TEST(RasterizerTest, LabelsPropagate) {
  const Camera camera = IdentityCamera(100, 80, 90, 49.5, 39.5);
  LabeledMesh mesh;
  AppendEllipsoid({-0.3f, 0, 2}, Vec3f::Constant(0.25f), Vec3f::UnitY(), 12, 16, 3, &mesh);
  AppendEllipsoid({0.3f, 0, 2.5f}, Vec3f::Constant(0.3f), Vec3f::UnitY(), 12, 16, 7, &mesh);
  RasterBuffers buffers;
  Rasterize(RasterOptions(), camera, mesh.positions, mesh.faces, mesh.face_labels, &buffers);
  int count3 = 0, count7 = 0;
  for (size_t i = 0; i < buffers.face_id.size(); ++i) {
    const int32_t f = buffers.face_id[i];
    const uint8_t expected = f < 0 ? kNoRasterLabel : mesh.face_labels[f];
    ASSERT_EQ(buffers.labels[i], expected);
    count3 += expected == 3;
    count7 += expected == 7;
  }
  EXPECT_GT(count3, 100);
  EXPECT_GT(count7, 100);
  // Without labels every pixel is unlabelled; without the option the buffer is empty.
  Rasterize(RasterOptions(), camera, mesh.positions, mesh.faces, {}, &buffers);
  for (uint8_t label : buffers.labels) ASSERT_EQ(label, kNoRasterLabel);
  RasterOptions no_labels;
  no_labels.compute_labels = false;
  Rasterize(no_labels, camera, mesh.positions, mesh.faces, mesh.face_labels, &buffers);
  EXPECT_TRUE(buffers.labels.empty());
}

// Compares the fast rasterizer with the reference; returns the fraction of differing face ids.
double CompareWithReference(const RasterOptions& options, const Camera& camera,
                            const LabeledMesh& mesh, double depth_tolerance = 1e-4) {
  RasterBuffers fast, reference;
  Rasterize(options, camera, mesh.positions, mesh.faces, mesh.face_labels, &fast);
  RasterizeReference(options, camera, mesh.positions, mesh.faces, mesh.face_labels, &reference);
  // With one sample per pixel, every pixel of the same face must agree; with supersampling the
  // front-most sample may differ where the two disagree on a sample at an edge, so such pixels
  // count as differing instead.
  const bool strict = options.supersample == 1;
  int differing = 0;
  for (size_t i = 0; i < fast.face_id.size(); ++i) {
    if (fast.face_id[i] != reference.face_id[i]) {
      ++differing;
      continue;
    }
    if (fast.face_id[i] < 0) {
      EXPECT_TRUE(std::isinf(fast.depth[i]));
      continue;
    }
    if (options.compute_labels) EXPECT_EQ(fast.labels[i], reference.labels[i]);
    const bool depth_ok =
        std::abs(fast.depth[i] - reference.depth[i]) <= depth_tolerance * reference.depth[i];
    const bool bary_ok = !options.compute_barycentrics ||
                         (fast.barycentrics[i] - reference.barycentrics[i]).norm() < 1e-3;
    if (strict) {
      EXPECT_TRUE(depth_ok) << "pixel " << i << " depth " << fast.depth[i] << " vs "
                            << reference.depth[i];
      EXPECT_TRUE(bary_ok) << "pixel " << i;
    } else if (!depth_ok || !bary_ok) {
      ++differing;
    }
  }
  if (options.compute_coverage) {
    int coverage_differing = 0;
    for (size_t i = 0; i < fast.coverage.size(); ++i) {
      coverage_differing += std::abs(fast.coverage[i] - reference.coverage[i]) > 1;
    }
    EXPECT_LE(coverage_differing, differing + 0.001 * fast.coverage.size());
  }
  return static_cast<double>(differing) / fast.face_id.size();
}

// A triangle with one corner behind the camera renders the part in front of the near plane.
TEST(RasterizerTest, NearPlaneClipsCrossingTriangles) {
  const Camera camera = IdentityCamera(120, 90, 100, 59.5, 44.5);
  RasterOptions options;
  options.near_plane = 0.5;
  options.compute_barycentrics = true;
  LabeledMesh mesh;
  mesh.positions = {{-0.6f, 0.4f, 2.0f}, {0.8f, 0.3f, 2.5f}, {0.1f, -0.5f, -1.0f},  // crossing
                    {-2, 0.6f, 0.2f},    {2, 0.6f, 0.2f},    {0, 0.7f, -2.0f},     // all behind
                    {-50, 0.45f, 0.3f},  {50, 0.45f, 0.3f},  {0, 0.55f, 40.0f}};   // huge floor
  mesh.faces = {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}};
  mesh.face_labels = {1, 2, 3};
  RasterBuffers buffers;
  Rasterize(options, camera, mesh.positions, mesh.faces, mesh.face_labels, &buffers);
  int crossing = 0, floor = 0;
  for (size_t i = 0; i < buffers.face_id.size(); ++i) {
    EXPECT_NE(buffers.face_id[i], 1);
    crossing += buffers.face_id[i] == 0;
    floor += buffers.face_id[i] == 2;
    if (buffers.face_id[i] >= 0) EXPECT_GE(buffers.depth[i], options.near_plane * (1 - 1e-6));
  }
  EXPECT_GT(crossing, 500);
  EXPECT_GT(floor, 500);
  EXPECT_LT(CompareWithReference(options, camera, mesh), 0.005);
}

// A vertical edge at u = 10.25 covers 3 of 4 sample columns of pixel 10 with 4 x 4 samples.
TEST(RasterizerTest, SupersamplingGivesFractionalCoverage) {
  const Camera camera = IdentityCamera(24, 16, 30, 11.5, 7.5);
  const std::vector<Vec3f> positions = {
      PointAtPixel(camera, -5, -5, 1.0), PointAtPixel(camera, 10.25, -5, 1.0),
      PointAtPixel(camera, 10.25, 30, 1.0), PointAtPixel(camera, -5, 30, 1.0)};
  const std::vector<Vec3i> faces = {{0, 1, 2}, {0, 2, 3}};
  RasterOptions options;
  options.supersample = 4;
  RasterBuffers buffers;
  Rasterize(options, camera, positions, faces, {}, &buffers);
  for (int y = 0; y < camera.height; ++y) {
    EXPECT_EQ(buffers.coverage[buffers.Index(9, y)], 255);
    EXPECT_EQ(buffers.coverage[buffers.Index(10, y)], (12 * 255 + 8) / 16);
    EXPECT_EQ(buffers.coverage[buffers.Index(11, y)], 0);
    EXPECT_GE(buffers.face_id[buffers.Index(10, y)], 0);
  }

  // A disc: the summed coverage approximates its area, and edge pixels are fractional.
  LabeledMesh disc;
  const Vec3f center = PointAtPixel(camera, 11.3, 7.1, 1.0);
  AppendEllipsoid(center, Vec3f(0.2f, 0.2f, 0.001f), Vec3f::UnitY(), 64, 128, 0, &disc);
  options.supersample = 8;
  Rasterize(options, camera, disc.positions, disc.faces, {}, &buffers);
  double area = 0;
  int fractional = 0;
  for (uint8_t c : buffers.coverage) {
    area += c / 255.0;
    fractional += c > 0 && c < 255;
  }
  const double radius_px = 0.2 * camera.fx;
  EXPECT_NEAR(area, M_PI * radius_px * radius_px, 0.01 * M_PI * radius_px * radius_px);
  EXPECT_GT(fractional, 20);
}

LabeledMesh RandomMesh(std::mt19937* rng, int num_triangles) {
  std::uniform_real_distribution<float> uniform(-1, 1);
  LabeledMesh mesh;
  for (int t = 0; t < num_triangles; ++t) {
    const Vec3f c(uniform(*rng), uniform(*rng), 3 + uniform(*rng));
    for (int k = 0; k < 3; ++k) {
      mesh.positions.push_back(c + 0.3f * Vec3f(uniform(*rng), uniform(*rng), uniform(*rng)));
    }
    mesh.faces.emplace_back(3 * t, 3 * t + 1, 3 * t + 2);
    mesh.face_labels.push_back(static_cast<uint8_t>(t % 16));
  }
  AppendEllipsoid({0.2f, 0.1f, 3.2f}, {0.6f, 0.5f, 0.4f}, Vec3f(0.3f, 1, 0.2f), 20, 30, 5, &mesh);
  return mesh;
}

TEST(RasterizerTest, FastAgreesWithReferenceOnRandomMesh) {
  std::mt19937 rng(42);
  const LabeledMesh mesh = RandomMesh(&rng, 300);
  const Camera camera = LookAtCamera("random", Vec3d(0.4, -0.3, 0.2), Vec3d(0, 0, 3),
                                     Vec3d(0, 1, 0), 50, 200, 150);
  for (int s : {1, 2}) {
    for (bool cull : {false, true}) {
      RasterOptions options;
      options.supersample = s;
      options.cull_back_faces = cull;
      options.compute_barycentrics = true;
      SCOPED_TRACE(testing::Message() << "supersample " << s << " cull " << cull);
      EXPECT_LT(CompareWithReference(options, camera, mesh), 0.005);
    }
  }
}

TEST(RasterizerTest, ParallelIsIdenticalToSerial) {
  const LabeledMesh body = MakeProceduralBody(16, 16);
  const Camera camera = LookAtCamera("body", Vec3d(1.0, 1.2, 2.5), Vec3d(0, 0.9, 0),
                                     Vec3d(0, 1, 0), 40, 300, 225);
  for (int s : {1, 2}) {
    RasterOptions options;
    options.supersample = s;
    options.compute_barycentrics = true;
    RasterBuffers serial, parallel;
    Rasterize(options, camera, body.positions, body.faces, body.face_labels, &serial);
    options.parallel = true;
    Rasterize(options, camera, body.positions, body.faces, body.face_labels, &parallel);
    EXPECT_EQ(serial.face_id, parallel.face_id);
    EXPECT_EQ(serial.depth, parallel.depth);
    EXPECT_EQ(serial.labels, parallel.labels);
    EXPECT_EQ(serial.coverage, parallel.coverage);
    EXPECT_TRUE(serial.barycentrics == parallel.barycentrics);
  }
}

// The procedural body is closed and outward-facing: culling back faces leaves the same image.
TEST(RasterizerTest, BackFaceCullingKeepsClosedMeshImage) {
  const LabeledMesh body = MakeProceduralBody(16, 16);
  for (size_t f = 0; f < body.faces.size(); f += 97) {
    // Outward normals: the face normal points away from its part's centre (the mean of the part's
    // vertices is inside the ellipsoid), checked on a sample of faces.
    const Vec3f a = body.positions[body.faces[f][0]], b = body.positions[body.faces[f][1]];
    const Vec3f c = body.positions[body.faces[f][2]];
    const int part_begin = static_cast<int>(f / 480) * (1 + 15 * 16 + 1);
    Vec3f part_center = Vec3f::Zero();
    for (int v = part_begin; v < part_begin + 242; ++v) part_center += body.positions[v];
    part_center /= 242;
    EXPECT_GT((b - a).cross(c - a).dot((a + b + c) / 3 - part_center), 0) << "face " << f;
  }
  const Camera camera = LookAtCamera("body", Vec3d(-1.0, 1.5, 2.8), Vec3d(0, 0.9, 0),
                                     Vec3d(0, 1, 0), 40, 240, 180);
  RasterOptions options;
  RasterBuffers all, culled;
  Rasterize(options, camera, body.positions, body.faces, body.face_labels, &all);
  options.cull_back_faces = true;
  Rasterize(options, camera, body.positions, body.faces, body.face_labels, &culled);
  int differing = 0;
  for (size_t i = 0; i < all.face_id.size(); ++i) differing += all.face_id[i] != culled.face_id[i];
  EXPECT_LT(differing, 0.002 * all.face_id.size());
  EXPECT_GT(CountCovered(all), 2000);

  // A single triangle facing the camera is kept; reversed, it is culled.
  const Camera front = IdentityCamera(40, 30, 40, 19.5, 14.5);
  const std::vector<Vec3f> tri = {{0, -0.5f, 2}, {-0.5f, 0.5f, 2}, {0.5f, 0.5f, 2}};
  RasterBuffers buffers;
  // (b - a) x (c - a) = (-0.5, 1, 0) x (0.5, 1, 0) = (0, 0, -1): toward the camera.
  Rasterize(options, front, tri, {Vec3i(0, 1, 2)}, {}, &buffers);
  EXPECT_GT(CountCovered(buffers), 50);
  Rasterize(options, front, tri, {Vec3i(0, 2, 1)}, {}, &buffers);
  EXPECT_EQ(CountCovered(buffers), 0);
}

TEST(RasterizerTest, PerFaceCullingSkipsOnlyTheFlaggedBackFaces) {
  // Two triangles facing away from the camera, side by side; only the first is flagged.
  const Camera front = IdentityCamera(40, 30, 40, 19.5, 14.5);
  const std::vector<Vec3f> tris = {{-0.4f, -0.4f, 2}, {-0.1f, 0.4f, 2}, {-0.7f, 0.4f, 2},
                                   {0.4f, -0.4f, 2},  {0.7f, 0.4f, 2},  {0.1f, 0.4f, 2}};
  const std::vector<Vec3i> faces = {Vec3i(0, 1, 2), Vec3i(3, 4, 5)};
  RasterOptions options;
  RasterBuffers drawn;
  Rasterize(options, front, tris, faces, {}, &drawn);
  int first = 0, second = 0;
  for (int32_t id : drawn.face_id) first += id == 0, second += id == 1;
  ASSERT_GT(first, 20);
  ASSERT_GT(second, 20);
  const std::vector<uint8_t> flags = {1, 0};
  options.cull_faces = &flags;
  options.cull_back_faces = true;  // the flags decide, not the global switch
  for (bool reference : {false, true}) {
    RasterBuffers culled;
    if (reference) RasterizeReference(options, front, tris, faces, {}, &culled);
    else Rasterize(options, front, tris, faces, {}, &culled);
    int kept_first = 0, kept_second = 0;
    for (int32_t id : culled.face_id) kept_first += id == 0, kept_second += id == 1;
    EXPECT_EQ(kept_first, 0) << "reference " << reference;
    EXPECT_EQ(kept_second, second) << "reference " << reference;
  }
  const std::vector<uint8_t> too_few = {1};
  options.cull_faces = &too_few;
  EXPECT_THROW(Rasterize(options, front, tris, faces, {}, &drawn), InputError);
}

TEST(RasterizerTest, RejectsBadInput) {
  const Camera camera = IdentityCamera(10, 10, 10, 4.5, 4.5);
  RasterBuffers buffers;
  const std::vector<Vec3f> positions = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  EXPECT_THROW(Rasterize(RasterOptions(), camera, positions, {Vec3i(0, 1, 3)}, {}, &buffers),
               InputError);
  EXPECT_THROW(Rasterize(RasterOptions(), camera, positions, {Vec3i(0, 1, 2)}, {1, 2}, &buffers),
               InputError);
  RasterOptions options;
  options.supersample = 0;
  EXPECT_THROW(Rasterize(options, camera, positions, {Vec3i(0, 1, 2)}, {}, &buffers), InputError);
  options = RasterOptions();
  options.near_plane = 0;
  EXPECT_THROW(options.Check(), InputError);
}

}  // namespace
}  // namespace vbc
