#include "vbc/synthesis/synth.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <set>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "vbc/body/mesh.h"
#include "vbc/body/skinning.h"
#include "vbc/raster/rasterizer.h"
#include "vbc/studio/shadow_map.h"
#include "vbc/synthesis/lighting.h"
#include "vbc/synthesis/nearest_pixel.h"
#include "vbc/synthesis/poisson.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/lru_cache.h"
#include "vbc/util/parallel.h"
#include "vbc/util/timer.h"

namespace vbc {

namespace {

constexpr uint8_t kNone = kNoBodyPart;
// Grid cell of the shadow caster's vertex clusters, metres: the shadow is blurred over more than
// this, and the caster has a quarter of the mesh's faces (sample actor: 7,180 of 28,796; the
// sample Boxing run's full mode: compositing 18.8 -> 6.2 ms per frame over both threads, PSNR
// and tDE within 0.003 dB and 0.001).
constexpr float kShadowCasterCellM = 0.02f;

// ---- Rendering of a posed mesh in a camera ---------------------------------------------------

struct MeshView {
  Camera camera;
  std::vector<Vec3f> positions;  // posed, world
  std::vector<Vec3f> normals;    // posed, world
  std::vector<Vec3f> irradiance;  // per vertex, the lighting's (relighting; empty without)
  RasterBuffers buffers;
  int width = 0, height = 0;
  uint8_t Label(int x, int y) const { return buffers.labels[y * width + x]; }
  float Depth(int x, int y) const { return buffers.depth[y * width + x]; }
};

// The actor posed and rasterized by `camera`; `cull_faces` (one flag per face, or null) says whose
// back faces are skipped.
MeshView RenderMesh(const Actor& actor, const Pose& pose, const Camera& camera, int supersample,
                    bool barycentrics, const std::vector<uint8_t>* cull_faces) {
  MeshView v;
  v.camera = camera;
  v.width = camera.width;
  v.height = camera.height;
  SkinMesh(actor.mesh.positions, actor.mesh.normals, actor.weights, SkinningTransforms(actor.skeleton, pose),
           &v.positions, &v.normals);
  // An actor without rest normals (relighting needs them): the posed mesh's own.
  if (v.normals.size() != v.positions.size()) v.normals = ComputeVertexNormals(v.positions, actor.mesh.faces, actor.mesh.weld);
  RasterOptions raster;
  raster.supersample = supersample;
  raster.compute_labels = true;
  raster.compute_coverage = supersample > 1;
  raster.compute_barycentrics = barycentrics;
  raster.cull_faces = cull_faces;
  Rasterize(raster, camera, v.positions, actor.mesh.faces, actor.face_parts, &v.buffers);
  return v;
}

// Whether a surface point (world) is on `view`'s z-buffer where it projects (undistorted, as the
// rasterizer projects).
bool CentroidVisible(const MeshView& view, const Vec3f& point) {
  const Vec3d pc = view.camera.cam_from_world * point.cast<double>();
  if (!(pc.z() > 1e-9)) return false;
  const Vec2d pixel = view.camera.ProjectUndistortedCam(pc);
  const int x = static_cast<int>(std::lround(pixel.x())), y = static_cast<int>(std::lround(pixel.y()));
  if (x < 0 || y < 0 || x >= view.width || y >= view.height) return false;
  return std::abs(pc.z() - view.Depth(x, y)) < 0.015 + 0.01 * pc.z();
}

// Pixel box that `points` (world) project into, as the rasterizer projects them (no distortion),
// with a pixel's margin and clipped to the image; the whole image when one lies behind the camera.
cv::Rect ProjectedBox(const Camera& camera, const std::vector<Vec3f>& points) {
  const cv::Rect image(0, 0, camera.width, camera.height);
  Eigen::AlignedBox2d box;
  for (const Vec3f& p : points) {
    const Vec3d c = camera.cam_from_world * p.cast<double>();
    if (!(c.z() > 1e-6)) return image;
    box.extend(camera.ProjectUndistortedCam(c));
  }
  if (box.isEmpty()) return cv::Rect();
  // Clamped before the conversion to int (a point near the camera's plane projects far out).
  const Vec2d low(-2, -2), high(camera.width + 2, camera.height + 2);
  const Vec2d lo = box.min().cwiseMax(low).cwiseMin(high), hi = box.max().cwiseMax(low).cwiseMin(high);
  return cv::Rect(cv::Point(static_cast<int>(std::floor(lo.x())) - 1, static_cast<int>(std::floor(lo.y())) - 1),
                  cv::Point(static_cast<int>(std::ceil(hi.x())) + 2, static_cast<int>(std::ceil(hi.y())) + 2)) &
         image;
}

// Projection of vertex `i` and whether it is the visible surface there (its part is the pixel's
// label and it lies on the z-buffer).
bool VisibleVertex(const MeshView& view, const Actor& actor, int i, Vec2d* pixel) {
  double z = 0;
  if (!view.camera.Project(view.positions[i].cast<double>(), pixel, &z)) return false;
  // The rasterizer ignores distortion; so do these projections.
  const Vec3d pc = view.camera.cam_from_world * view.positions[i].cast<double>();
  *pixel = view.camera.ProjectUndistortedCam(pc);
  const int x = static_cast<int>(std::lround(pixel->x())), y = static_cast<int>(std::lround(pixel->y()));
  if (x < 0 || y < 0 || x >= view.width || y >= view.height) return false;
  if (view.Label(x, y) != actor.vertex_parts[i]) return false;
  const float depth = view.Depth(x, y);
  return std::abs(pc.z() - depth) < 0.015 + 0.01 * pc.z();
}

using ConnectedParts = std::array<std::array<bool, kNumBodyParts>, kNumBodyParts>;

// Whether neighbouring pixels a and b of `view` lie across an occlusion edge: both on the mesh, and
// a depth jump between them or parts that are not connected (an arm over the torso).
bool OcclusionEdge(const MeshView& view, const ConnectedParts& connected, double depth_edge_m, int ax, int ay,
                   int bx, int by) {
  const uint8_t l = view.Label(ax, ay), m = view.Label(bx, by);
  if (l == kNone || m == kNone) return false;
  return std::abs(view.Depth(bx, by) - view.Depth(ax, ay)) > depth_edge_m || (m != l && !connected[l][m]);
}

// Pixels on both sides of the occlusion edges (OcclusionEdge) inside the foreground.
cv::Mat OcclusionEdges(const MeshView& view, const ConnectedParts& connected, double depth_edge_m) {
  cv::Mat edges = cv::Mat::zeros(view.height, view.width, CV_8UC1);
  for (int y = 0; y < view.height; ++y) {
    uint8_t* e = edges.ptr<uint8_t>(y);
    for (int x = 0; x < view.width; ++x) {
      if (view.Label(x, y) == kNone) continue;
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}}) {
        const int nx = x + dx, ny = y + dy;
        if (nx >= view.width || ny >= view.height) continue;
        if (OcclusionEdge(view, connected, depth_edge_m, x, y, nx, ny)) {
          e[x] = 255;
          edges.at<uint8_t>(ny, nx) = 255;
        }
      }
    }
  }
  return edges;
}

// `mask` (CV_8UC1) dilated (radius > 0) or eroded (radius < 0) by a disc of |radius| pixels.
cv::Mat MorphDisc(const cv::Mat& mask, int radius) {
  if (radius == 0) return mask;
  const int r = std::abs(radius);
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
  cv::Mat out;
  if (radius > 0) {
    cv::dilate(mask, out, disc);
  } else {
    cv::erode(mask, out, disc);
  }
  return out;
}

// Occlusion edges inside the foreground, dilated by `radius` (deghosting's band; none for radius <= 0).
cv::Mat DiscontinuityMask(const MeshView& view, const ConnectedParts& connected, double depth_edge_m, int radius) {
  if (radius <= 0) return cv::Mat::zeros(view.height, view.width, CV_8UC1);
  return MorphDisc(OcclusionEdges(view, connected, depth_edge_m), radius);
}

// The paper's deghosting radius is in pixels of its 1296-pixel-wide cameras.
int DeghostRadius(int paper_px, int source_width) {
  if (paper_px <= 0) return 0;
  return std::max(1, static_cast<int>(std::lround(paper_px * source_width / 1296.0)));
}

// A source's foreground mask eroded by --mask-erode (in the paper's pixels, like deghosting), so
// the silhouette's rim, where the actor is mixed with the backdrop, is not used.
cv::Mat ErodedSourceMask(const cv::Mat& mask, int mask_erode_px) {
  return MorphDisc(mask, -DeghostRadius(mask_erode_px, mask.cols));
}

// Spread of the alternates' robust weights (SynthOptions::alternates), 8-bit levels: a source
// whose colour is farther than this from the others' medoid counts little (131_01 full: 12 and 35
// levels gave 27.50 and 27.48 dB, 20 gave 27.49).
constexpr float kAlternateSigma = 15.0f;
// The debug source layer's colour of pixels the alternates filled.
const cv::Vec3b kAlternateDebugColour(235, 235, 235);

// Index of the medoid of colours[0, n): the colour with the least summed Euclidean distance to
// the others; ties go to the first (F_static's vote: the better-ranked camera).
template <typename Colour>
int MedoidIndex(const Colour* colours, int n) {
  int pick = 0;
  double best = std::numeric_limits<double>::infinity();
  for (int a = 0; a < n; ++a) {
    double cost = 0;
    for (int c = 0; c < n; ++c) cost += cv::norm(cv::Vec3d(colours[a]) - cv::Vec3d(colours[c]));
    if (cost < best) best = cost, pick = a;
  }
  return pick;
}

// One colour from the sources' colours of a pixel (not empty): the colour itself, the mean of
// two, or for three and more the mean weighted by exp(-d^2 * inv_two_sigma_sq), d the RMS
// distance over the channels to the medoid.
cv::Vec3b CombineColours(const std::vector<cv::Vec3f>& colours, float inv_two_sigma_sq) {
  cv::Vec3f mean(0, 0, 0);
  if (colours.size() < 3) {
    for (const cv::Vec3f& c : colours) mean += c;
    mean /= static_cast<float>(colours.size());
  } else {
    const size_t medoid = MedoidIndex(colours.data(), static_cast<int>(colours.size()));
    float total = 0;
    for (const cv::Vec3f& c : colours) {
      const cv::Vec3f d = c - colours[medoid];
      const float w = std::exp(-d.dot(d) / 3.0f * inv_two_sigma_sq);
      mean += w * c;
      total += w;
    }
    mean /= total;
  }
  return cv::Vec3b(cv::saturate_cast<uint8_t>(mean[0]), cv::saturate_cast<uint8_t>(mean[1]),
                   cv::saturate_cast<uint8_t>(mean[2]));
}

cv::Vec3b SampleBilinear(const cv::Mat& image, float x, float y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const float fx = x - x0, fy = y - y0;
  const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
  const int xa = std::max(x0, 0), ya = std::max(y0, 0);
  const cv::Vec3b& a = image.at<cv::Vec3b>(ya, xa);
  const cv::Vec3b& b = image.at<cv::Vec3b>(ya, x1);
  const cv::Vec3b& c = image.at<cv::Vec3b>(y1, xa);
  const cv::Vec3b& d = image.at<cv::Vec3b>(y1, x1);
  cv::Vec3b out;
  for (int k = 0; k < 3; ++k) {
    const float top = a[k] + fx * (b[k] - a[k]);
    const float bottom = c[k] + fx * (d[k] - c[k]);
    out[k] = cv::saturate_cast<uint8_t>(top + fy * (bottom - top));
  }
  return out;
}

float SampleBilinear1(const cv::Mat& image, float x, float y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const float fx = x - x0, fy = y - y0;
  const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
  const int xa = std::max(x0, 0), ya = std::max(y0, 0);
  const float a = image.at<uint8_t>(ya, xa), b = image.at<uint8_t>(ya, x1);
  const float c = image.at<uint8_t>(y1, xa), d = image.at<uint8_t>(y1, x1);
  const float top = a + fx * (b - a), bottom = c + fx * (d - c);
  return top + fy * (bottom - top);
}

// The shadow caster: the rest mesh's vertices clustered on a grid of `cell` metres within each
// body part (a cluster never joins two parts, which separate in other poses), and the faces whose
// corners fall into three different clusters. Posed, a cluster sits at its vertices' mean.
struct ShadowCaster {
  std::vector<int> cluster_of;          // per mesh vertex
  std::vector<int> cluster_size;
  std::vector<Vec3i> faces;             // over clusters
};

ShadowCaster MakeShadowCaster(const Actor& actor, float cell) {
  ShadowCaster c;
  const std::vector<Vec3f>& rest = actor.mesh.positions;
  std::map<std::array<int, 4>, int> ids;
  c.cluster_of.resize(rest.size());
  for (size_t i = 0; i < rest.size(); ++i) {
    const int part = i < actor.vertex_parts.size() ? actor.vertex_parts[i] : 0;
    const std::array<int, 4> key = {static_cast<int>(std::floor(rest[i].x() / cell)),
                                     static_cast<int>(std::floor(rest[i].y() / cell)),
                                     static_cast<int>(std::floor(rest[i].z() / cell)), part};
    const auto [it, fresh] = ids.emplace(key, static_cast<int>(ids.size()));
    if (fresh) c.cluster_size.push_back(0);
    c.cluster_of[i] = it->second;
    ++c.cluster_size[it->second];
  }
  std::set<std::array<int, 3>> seen;
  for (const Vec3i& f : actor.mesh.faces) {
    const Vec3i k(c.cluster_of[f[0]], c.cluster_of[f[1]], c.cluster_of[f[2]]);
    if (k[0] == k[1] || k[1] == k[2] || k[0] == k[2]) continue;
    std::array<int, 3> sorted = {k[0], k[1], k[2]};
    std::sort(sorted.begin(), sorted.end());
    if (seen.insert(sorted).second) c.faces.push_back(k);
  }
  return c;
}

// The caster posed with the mesh at `positions`: each cluster at its vertices' mean.
std::vector<Vec3f> PosedCaster(const ShadowCaster& caster, const std::vector<Vec3f>& positions) {
  std::vector<Vec3f> posed(caster.cluster_size.size(), Vec3f::Zero());
  for (size_t i = 0; i < caster.cluster_of.size(); ++i) posed[caster.cluster_of[i]] += positions[i];
  for (size_t k = 0; k < posed.size(); ++k) posed[k] /= static_cast<float>(caster.cluster_size[k]);
  return posed;
}

// Per vertex, the visibility of the main light (toward `to_light`, world) on the mesh posed at
// `positions`: a 256 x 256 shadow map of the shadow caster (vertex clusters, a quarter of the
// faces) over its bounding sphere, bilinear lookups.
std::vector<float> VertexLightVisibility(const ShadowCaster& caster, const std::vector<Vec3f>& positions,
                                         const std::vector<Vec3f>& normals, const Vec3f& to_light) {
  const std::vector<Vec3f> posed = PosedCaster(caster, positions);
  Vec3f lo = Vec3f::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
  for (const Vec3f& p : posed) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Vec3f center = 0.5f * (lo + hi);
  float radius = 0;
  for (const Vec3f& p : posed) radius = std::max(radius, (p - center).squaredNorm());
  ShadowMap map;
  RasterBuffers buffers;
  map.Build(to_light, posed, caster.faces, center, std::sqrt(radius), 256, &buffers);
  std::vector<float> visibility(positions.size());
  for (size_t v = 0; v < positions.size(); ++v) {
    visibility[v] = map.Visibility(positions[v], normals[v].normalized(), 0.015f, 1.5f, 0);
  }
  return visibility;
}

// Farthest-point samples of each part's vertices on the rest mesh: constraint vertices spread
// over the whole part.
std::vector<std::vector<int>> ConstraintVertices(const Actor& actor, int per_part) {
  std::vector<std::vector<int>> by_part(kNumBodyParts);
  for (int i = 0; i < static_cast<int>(actor.vertex_parts.size()); ++i) {
    if (actor.vertex_parts[i] < kNumBodyParts) by_part[actor.vertex_parts[i]].push_back(i);
  }
  std::vector<std::vector<int>> out(kNumBodyParts);
  for (int k = 0; k < kNumBodyParts; ++k) {
    const std::vector<int>& verts = by_part[k];
    if (verts.empty()) continue;
    std::vector<float> dist(verts.size(), std::numeric_limits<float>::infinity());
    // Start at the vertex farthest from the part's centroid (deterministic).
    Vec3f centroid = Vec3f::Zero();
    for (int v : verts) centroid += actor.mesh.positions[v];
    centroid /= static_cast<float>(verts.size());
    size_t next = 0;
    float best = -1;
    for (size_t i = 0; i < verts.size(); ++i) {
      const float d = (actor.mesh.positions[verts[i]] - centroid).squaredNorm();
      if (d > best) best = d, next = i;
    }
    const int count = std::min<int>(per_part, static_cast<int>(verts.size()));
    for (int s = 0; s < count; ++s) {
      out[k].push_back(verts[next]);
      const Vec3f& p = actor.mesh.positions[verts[next]];
      float far = -1;
      size_t far_i = 0;
      for (size_t i = 0; i < verts.size(); ++i) {
        dist[i] = std::min(dist[i], (actor.mesh.positions[verts[i]] - p).squaredNorm());
        if (dist[i] > far) far = dist[i], far_i = i;
      }
      next = far_i;
    }
  }
  return out;
}

}  // namespace

// ---- Lighting (lighting.h) ------------------------------------------------------------------

constexpr int kLightingVertexStep = 4;  // every 4th vertex is sampled
constexpr int kLightingCacheVersion = 3;  // 3: per-part lighting

// The vertex's body part for per-part lighting, or -1.
int LightingPart(const Actor& actor, int vertex) {
  const uint8_t p = actor.vertex_parts[vertex];
  return p < kNumBodyParts ? p : -1;
}

// Samples for the lighting fit: `frames_per_sequence` frames spread evenly over every sequence,
// every camera, every kLightingVertexStep-th vertex where it is the visible surface, inside the
// (eroded) mask, away from occlusion edges (deghosting's band) and seen at most 70 degrees off its
// normal (grazing views blur the colour with the neighbours').
std::vector<LightingSample> CollectLightingSamples(const Database& database, const Actor& actor,
                                                   const ConnectedParts& connected, const SynthOptions& o,
                                                   const std::vector<uint8_t>& closed_faces, const ShadowCaster& caster,
                                                   const Vec3f& to_light) {
  struct Image { int sequence, frame, camera; };
  std::vector<Image> images;
  for (const SequenceInfo& seq : database.Sequences()) {
    const std::vector<int> done = database.CompletedFrames(seq.id);
    if (done.empty()) continue;
    const int n = std::min<int>(o.lighting_frames, static_cast<int>(done.size()));
    for (int k = 0; k < n; ++k) {
      const int frame = done[(2 * k + 1) * done.size() / (2 * n)];
      for (int c = 0; c < database.NumCameras(); ++c) images.push_back({seq.id, frame, c});
    }
  }
  const std::vector<Camera>& cameras = database.Cameras();
  std::vector<std::vector<LightingSample>> per_image(images.size());
  ParallelFor(static_cast<int64_t>(images.size()), [&](int64_t i) {
    const Image& im = images[i];
    const std::optional<FramePose> pose = database.LoadFramePose(im.sequence, im.frame, PoseKind::kTracked);
    if (!pose) return;
    const MeshView view = RenderMesh(actor, pose->pose, cameras[im.camera], 1, false, &closed_faces);
    const cv::Mat image = database.ReadImage(im.sequence, im.frame, im.camera);
    const cv::Mat mask = ErodedSourceMask(database.ReadMask(im.sequence, im.frame, im.camera), o.mask_erode_px);
    const cv::Mat ghost = DiscontinuityMask(view, connected, o.depth_edge_m, std::max(1, DeghostRadius(o.deghost_px, view.width)));
    const Vec3f eye = view.camera.CenterInWorld().cast<float>();
    const std::vector<float> visibility = VertexLightVisibility(caster, view.positions, view.normals, to_light);
    for (int v = 0; v < actor.mesh.num_vertices(); v += kLightingVertexStep) {
      Vec2d px;
      if (!VisibleVertex(view, actor, v, &px)) continue;
      const int x = static_cast<int>(std::lround(px.x())), y = static_cast<int>(std::lround(px.y()));
      if (x < 1 || y < 1 || x >= view.width - 1 || y >= view.height - 1) continue;
      if (!mask.at<uint8_t>(y, x) || ghost.at<uint8_t>(y, x)) continue;
      const Vec3f n = view.normals[v].normalized();
      if (n.dot((eye - view.positions[v]).normalized()) < 0.34f) continue;
      const cv::Vec3b bgr = SampleBilinear(image, static_cast<float>(px.x()), static_cast<float>(px.y()));
      per_image[i].push_back({v, im.camera, Vec3f(SrgbByteToLinear(bgr[2]), SrgbByteToLinear(bgr[1]), SrgbByteToLinear(bgr[0])), n,
                              visibility[v], LightingPart(actor, v)});
    }
  });
  std::vector<LightingSample> samples;
  for (const std::vector<LightingSample>& s : per_image) samples.insert(samples.end(), s.begin(), s.end());
  return samples;
}

// What the fit depends on: a cached model with another key is fitted again.
Json LightingCacheKey(const Database& database, const Actor& actor, const SynthOptions& o) {
  return {{"version", kLightingCacheVersion}, {"frames_per_sequence", o.lighting_frames},
          {"vertex_step", kLightingVertexStep}, {"frame_views", database.TotalFrameViewCount()},
          {"sequences", database.Sequences().size()}, {"actor_vertices", actor.mesh.num_vertices()},
          {"mask_erode_px", o.mask_erode_px}, {"deghost_px", o.deghost_px}, {"depth_edge_m", o.depth_edge_m},
          {"per_part", o.lighting_per_part},
          {"to_light", {o.shadow_light_dir.x(), o.shadow_light_dir.y(), o.shadow_light_dir.z()}}};
}

// The database's lighting: from `lighting.json` in its folder when that was fitted with the same
// key, else fitted now and written there (atomically; skipped with a warning when the folder is
// not writable).
LightingModel DatabaseLighting(const Database& database, const Actor& actor, const ConnectedParts& connected,
                               const SynthOptions& o, const std::vector<uint8_t>& closed_faces,
                               const ShadowCaster& caster, Json* summary) {
  const std::filesystem::path path = database.folder() / "lighting.json";
  const Json key = LightingCacheKey(database, actor, o);
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    try {
      Json cached = ReadJsonFile(path);
      if (cached.value("key", Json()) == key) {
        const LightingModel model =
            cached.value("valid", false) ? LightingModel::FromJson(cached.at("model"), path.string()) : LightingModel();
        *summary = std::move(cached);
        (*summary)["source"] = "cache";
        (*summary)["file"] = path.string();
        return model;
      }
    } catch (const std::exception& e) {
      VBC_LOG_WARN("{}: {}; fitting the lighting again", path.string(), e.what());
    }
  }
  Timer timer;
  const Vec3f to_light = o.shadow_light_dir.normalized().cast<float>();
  const std::vector<LightingSample> samples =
      CollectLightingSamples(database, actor, connected, o, closed_faces, caster, to_light);
  LightingFitOptions fit_options;
  fit_options.per_part = o.lighting_per_part;
  const LightingFit fit = FitLighting(samples, actor.mesh.num_vertices(), database.NumCameras(), fit_options, to_light);
  VBC_LOG_INFO("lighting fitted on {} samples of {} vertices in {:.1f} s: relative residual {:.3f} flat, {:.3f} fitted{}",
               fit.samples, fit.vertices, timer.ElapsedMs() / 1000, fit.median_flat, fit.median_fitted,
               fit.model.valid() ? "" : " (too few samples: no relighting)");
  Json cache = fit.ToJson();
  cache["key"] = key;
  *summary = cache;
  (*summary)["source"] = "fitted";
  (*summary)["fit_ms"] = timer.ElapsedMs();
  try {
    WriteJsonFile(path, cache);
    (*summary)["file"] = path.string();
  } catch (const std::exception& e) {
    VBC_LOG_WARN("could not cache the lighting in {}: {}", path.string(), e.what());
  }
  return fit.model;
}

// ---- Options -------------------------------------------------------------------------------

std::string ToString(SynthMode mode) {
  switch (mode) {
    case SynthMode::kFull: return "full";
    case SynthMode::kStatic: return "static";
    case SynthMode::kBestFrame: return "best-frame";
  }
  return "?";
}

SynthMode SynthModeFromString(const std::string& name) {
  if (name == "full") return SynthMode::kFull;
  if (name == "static") return SynthMode::kStatic;
  if (name == "best-frame" || name == "best_frame") return SynthMode::kBestFrame;
  VBC_THROW_INPUT("--mode '{}': expected full, static or best-frame", name);
}

void SynthOptions::Check() const {
  mls.Check();
  color_fit.Check();
  temporal_filter.Check();
  if (constraints_per_part < 3) VBC_THROW_INPUT("constraints_per_part {} must be >= 3", constraints_per_part);
  if (deghost_px < 0 || deghost_px > 64) VBC_THROW_INPUT("--deghost {} must be in 0..64", deghost_px);
  if (mask_erode_px < 0 || mask_erode_px > 64) VBC_THROW_INPUT("--mask-erode {} must be in 0..64", mask_erode_px);
  if (!(depth_edge_m > 0)) VBC_THROW_INPUT("depth_edge_m {} must be > 0", depth_edge_m);
  if (!(head_face_share >= 0 && head_face_share <= 1)) VBC_THROW_INPUT("--head-face-share {} must be in [0, 1]", head_face_share);
  if (surface_px < 0 || surface_px > 256) VBC_THROW_INPUT("--surface-check {} must be in 0..256", surface_px);
  if (!(surface_depth_m > 0)) VBC_THROW_INPUT("surface_depth_m {} must be > 0", surface_depth_m);
  if (boundary_blend_px < 0 || boundary_blend_px > 64) VBC_THROW_INPUT("boundary_blend_px {} must be in 0..64", boundary_blend_px);
  if (max_fill_cameras < 0) VBC_THROW_INPUT("max_fill_cameras {} must be >= 0", max_fill_cameras);
  if (alternates < 0) VBC_THROW_INPUT("--blend-alternates {} must be >= 0", alternates);
  if (static_vote < 1 || static_vote > kMaxStaticVote) VBC_THROW_INPUT("--static-vote {} must be in 1..{}", static_vote, kMaxStaticVote);
  if (source_cache_mb < 0 || source_cache_mb > (1 << 20)) VBC_THROW_INPUT("--source-cache-mb {} must be in 0..1048576", source_cache_mb);
  if (color_match_frames < 1) VBC_THROW_INPUT("color_match_frames {} must be >= 1", color_match_frames);
  if (alpha_band_px < 0 || alpha_band_px > 32) VBC_THROW_INPUT("alpha_band_px {} must be in 0..32", alpha_band_px);
  if (alpha_band_inside_px < 0 || alpha_band_inside_px > 32) {
    VBC_THROW_INPUT("alpha_band_inside_px {} must be in 0..32", alpha_band_inside_px);
  }
  if (lighting_frames < 1 || lighting_frames > 1000) VBC_THROW_INPUT("--lighting-frames {} must be in 1..1000", lighting_frames);
  if (!(relight_max_gain >= 1 && relight_max_gain <= 16)) VBC_THROW_INPUT("--relight-max-gain {} must be in [1, 16]", relight_max_gain);
  if (shadow_lights < 0 || shadow_lights > 64) VBC_THROW_INPUT("--shadow-lights {} must be in 0..64", shadow_lights);
  if (!(shadow_strength >= 0 && shadow_strength <= 1)) VBC_THROW_INPUT("shadow_strength {} must be in [0, 1]", shadow_strength);
  if (!shadow_light_dir.allFinite() || !(shadow_light_dir.y() > 0.1 * shadow_light_dir.norm()))
    VBC_THROW_INPUT("--shadow-light ({}, {}, {}) must point up (y > 0.1 of its length)", shadow_light_dir.x(),
                    shadow_light_dir.y(), shadow_light_dir.z());
  if (!(shadow_spread_deg >= 0 && shadow_spread_deg <= 60)) VBC_THROW_INPUT("--shadow-spread {} must be in [0, 60]", shadow_spread_deg);
}

Json SynthOptions::ToJson() const {
  return {{"mode", ToString(mode)},
          {"mls", {{"kind", ToString(mls.kind)}, {"alpha", mls.alpha}, {"grid_step", mls.grid_step}}},
          {"constraints_per_part", constraints_per_part},
          {"deghost_px", deghost_px},
          {"mask_erode_px", mask_erode_px},
          {"depth_edge_m", depth_edge_m},
          {"surface_px", surface_px},
          {"surface_depth_m", surface_depth_m},
          {"boundary_blend_px", boundary_blend_px},
          {"max_fill_cameras", max_fill_cameras},
          {"transition_flow", transition_flow},
          {"alternates", alternates},
          {"color_adjust", color_adjust},
          {"temporal_blending", temporal_blending},
          {"color_match_sequences", color_match_sequences},
          {"color_match_frames", color_match_frames},
          {"head_source", head_source},
          {"head_face_share", head_face_share},
          {"poisson", poisson},
          {"static_vote", static_vote},
          {"relight", relight},
          {"lighting_per_part", lighting_per_part},
          {"lighting_frames", lighting_frames},
          {"relight_max_gain", relight_max_gain},
          {"alpha_band_px", alpha_band_px},
          {"alpha_band_inside_px", alpha_band_inside_px},
          {"shadow_lights", shadow_lights},
          {"shadow_light_dir", {shadow_light_dir.x(), shadow_light_dir.y(), shadow_light_dir.z()}},
          {"floor_y", floor_y},
          {"shadow_spread_deg", shadow_spread_deg},
          {"shadow_strength", shadow_strength},
          {"background_color", {background_color[0], background_color[1], background_color[2]}},
          {"source_cache_mb", source_cache_mb},
          {"color_fit", color_fit.ToJson()},
          {"temporal_filter", temporal_filter.ToJson()}};
}

// ---- Plan ----------------------------------------------------------------------------------

std::vector<PlanFrame> ParsePlanFrames(const Json& plan, const Database& database, const std::string& source) {
  std::map<int, int> frames_of_sequence;
  for (const SequenceInfo& s : database.Sequences()) frames_of_sequence[s.id] = s.num_frames;
  const int cameras = database.NumCameras();
  auto ref = [&](const Json& j, const std::string& where) {
    SourceRef r;
    if (!j.is_object() || !j.contains("db_sequence_id") || !j.contains("frame") || !j.contains("camera_index"))
      throw InputError(source, where, "malformed source reference (db_sequence_id, frame, camera_index expected)");
    constexpr int64_t kMaxIndex = std::numeric_limits<int>::max();
    r.sequence_id = static_cast<int>(JsonToInt(j["db_sequence_id"], source, where + ".db_sequence_id", 0, kMaxIndex));
    r.frame = static_cast<int>(JsonToInt(j["frame"], source, where + ".frame", 0, kMaxIndex));
    r.camera = static_cast<int>(JsonToInt(j["camera_index"], source, where + ".camera_index", 0, kMaxIndex));
    auto it = frames_of_sequence.find(r.sequence_id);
    if (it == frames_of_sequence.end())
      throw InputError(source, where,
                       fmt::format("database sequence id {} is not in {} (a plan of another database?)",
                                   r.sequence_id, database.folder().string()));
    if (r.frame < 0 || r.frame >= it->second || r.camera < 0 || r.camera >= cameras)
      throw InputError(source, where,
                       fmt::format("frame {} camera {} is outside the database ({} frames, {} cameras)",
                                   r.frame, r.camera, it->second, cameras));
    if (j.contains("camera") && j["camera"].is_string() &&
        j["camera"].get<std::string>() != database.Cameras()[r.camera].name)
      throw InputError(source, where,
                       fmt::format("camera '{}' is '{}' in the database (a plan of another database?)",
                                   j["camera"].get<std::string>(), database.Cameras()[r.camera].name));
    return r;
  };
  std::vector<PlanFrame> out;
  const Json& frames = plan.at("frames");
  int run_start = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const Json& f = frames[i];
    const std::string where = fmt::format("frames[{}]", i);
    PlanFrame p;
    p.target = static_cast<int>(i);
    p.sequence_to_sequence = f.value("how", "") == "sequence_to_sequence";
    p.match = ref(f.at("match"), where + ".match");
    for (const Json& o : f.value("other_cameras", Json::array())) p.others.push_back(ref(o, where + ".other_cameras"));
    if (f.contains("head") && f["head"].is_object()) p.head = ref(f["head"], where + ".head");
    if (f.contains("transition") && f["transition"].is_object()) {
      p.partner = ref(f["transition"].at("partner"), where + ".transition.partner");
      const Json& transition = f["transition"];
      if (transition.contains("partner_weight"))
        p.partner_weight = JsonToNumber(transition["partner_weight"], source, where + ".transition.partner_weight", 0, 1);
    }
    if (f.contains("best_frame") && f["best_frame"].is_object()) {
      p.best_frame = ref(f["best_frame"].at("match"), where + ".best_frame");
      for (const Json& o : f["best_frame"].value("other_cameras", Json::array()))
        p.best_frame_others.push_back(ref(o, where + ".best_frame.other_cameras"));
    } else {
      p.best_frame = p.match;
      p.best_frame_others = p.others;
    }
    for (const Json& a : f.value("alternates", Json::array())) p.alternates.push_back(ref(a, where + ".alternates"));
    // A run (sequence or hold) starts where the source does not continue the previous frame's.
    if (i > 0) {
      const SourceRef& prev = out.back().match;
      const bool continues = (prev.sequence_id == p.match.sequence_id && prev.camera == p.match.camera &&
                              (p.match.frame == prev.frame + 1 || p.match.frame == prev.frame));
      if (!continues) run_start = static_cast<int>(i);
    }
    p.run_start = run_start;
    out.push_back(std::move(p));
  }
  return out;
}

// ---- Implementation ------------------------------------------------------------------------

struct SourceView {
  MeshView view;
  int camera = -1;      // database camera index
  cv::Mat image, mask;  // CV_8UC3, CV_8UC1
  cv::Mat ghost;        // CV_8UC1, 255 = not usable (deghosting)
};

struct WarpOut {
  cv::Mat bgr;    // CV_8UC3
  cv::Mat valid;  // CV_8UC1
  cv::Mat alpha;  // CV_8UC1, the warped source mask
  cv::Mat ghost;  // CV_8UC1, target pixels whose source pixel was ignored (deghosting)
  int ghost_pixels = 0;
  int hidden_pixels = 0;  // target pixels rejected by the surface check
};

struct TargetView {
  MeshView view;
  cv::Mat silhouette;  // CV_8UC1, 255 where the query mesh covers the pixel centre
  cv::Mat coverage;    // CV_8UC1
  cv::Mat ext_label;   // CV_8UC1, labels extended alpha_band_px outside the silhouette
  cv::Mat band_other;  // CV_8UC1, the connected part across the nearest part boundary, or 255
  cv::Mat band_dist;   // CV_32F, distance to that boundary (pixels)
  cv::Rect box;        // bounding box of the labelled pixels (ext_label != kNone)
  std::vector<Vec2d> vertex_pixel;
  std::vector<uint8_t> vertex_visible;
};

struct Synthesizer::Impl {
  const Database* database = nullptr;
  const Actor* actor = nullptr;
  SynthOptions options;
  std::vector<QueryFrame> query_frames;
  std::vector<std::vector<int>> constraints;  // per part
  std::vector<uint8_t> is_face_facet;          // per facet: in actor->face_faces
  ConnectedParts connected{};
  // F_static: the first database frame, posed; per facet the camera that sees it best.
  std::vector<Vec3f> static_positions;
  std::vector<Vec3f> static_irradiance;  // per vertex (relighting)
  // Per facet, the cameras that saw it, best first (static_ranks entries, -1 after the last).
  std::vector<int8_t> static_cameras;
  int static_ranks = 0;
  std::vector<cv::Mat> static_images;
  std::vector<cv::Mat> static_masks;  // per camera, the first frame's mask eroded like the warps' masks
  std::vector<cv::Mat> static_clean;  // the same without deghosting's band
  std::vector<cv::Mat> static_edge_distance;  // per camera, CV_32F pixels to the nearest occlusion edge
  std::vector<std::vector<float>> static_depth;  // per camera, the first frame's z-buffer
  std::vector<Camera> cameras;
  ShadowCaster shadow_caster;
  LightingModel lighting;  // invalid = no relighting
  Json lighting_summary;
  // Colour matching of runs, cached by run start (deterministic: depends on the plan only).
  mutable std::mutex cache_mutex;
  mutable std::map<int, ColorTransform> run_color;
  std::unique_ptr<LruCache<SourceRef, SourceView>> source_cache;
  // Faces of the actor's closed surfaces, whose back faces every view culls (ClosedSurfaceFaces;
  // about a third less rasterization). Exact in exact arithmetic; in practice a nearly edge-on
  // face at a silhouette may snap to the other side: the sample actor's Boxing orbit changes in
  // 0.02% of its pixels, by 1 or 2 levels mostly, and its metrics within 0.001.
  std::vector<uint8_t> closed_faces;
  const std::vector<PlanFrame>* frames = nullptr;

  // The source view of `r`, from the cache when it holds it.
  std::shared_ptr<const SourceView> LoadSource(const SourceRef& r) const {
    return source_cache->GetOrMake(r, [&] { return MakeSource(r); }, [](const SourceView& s) {
      const RasterBuffers& b = s.view.buffers;
      return s.image.total() * s.image.elemSize() + s.mask.total() + s.ghost.total() +
             (s.view.positions.size() + s.view.normals.size() + s.view.irradiance.size()) * sizeof(Vec3f) +
             b.depth.size() * sizeof(float) +
             b.face_id.size() * sizeof(int32_t) + b.labels.size() + b.coverage.size() +
             b.barycentrics.size() * sizeof(Vec2f);
    });
  }

  SourceView MakeSource(const SourceRef& r) const {
    SourceView s;
    const std::optional<FramePose> pose = database->LoadFramePose(r.sequence_id, r.frame, PoseKind::kTracked);
    if (!pose)
      throw InputError(database->folder().string(), "",
                       fmt::format("sequence {} frame {} has no tracked pose", r.sequence_id, r.frame));
    s.view = RenderMesh(*actor, pose->pose, cameras[r.camera], 1, false, &closed_faces);
    s.camera = r.camera;
    s.view.irradiance = VertexIrradiance(s.view);
    s.image = database->ReadImage(r.sequence_id, r.frame, r.camera);
    s.mask = ErodedSourceMask(database->ReadMask(r.sequence_id, r.frame, r.camera), options.mask_erode_px);
    s.ghost = DiscontinuityMask(s.view, connected, options.depth_edge_m, DeghostRadius(options.deghost_px, s.view.width));
    s.view.buffers.scratch = RasterScratch();  // the rasterizer's working memory, not needed again
    return s;
  }

  TargetView PrepareTarget(int t) const {
    TargetView tv;
    const QueryFrame& q = query_frames[t];
    tv.view = RenderMesh(*actor, q.pose, q.camera, 2, true, &closed_faces);
    tv.view.irradiance = VertexIrradiance(tv.view);
    const int w = tv.view.width, h = tv.view.height;
    tv.silhouette = cv::Mat::zeros(h, w, CV_8UC1);
    tv.coverage = cv::Mat(h, w, CV_8UC1, tv.view.buffers.coverage.data()).clone();
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        if (tv.view.Label(x, y) != kNone && tv.coverage.at<uint8_t>(y, x) >= 128) tv.silhouette.at<uint8_t>(y, x) = 255;
      }
    }
    // Labels extended outside the silhouette by nearest-label propagation (alpha band).
    tv.ext_label = cv::Mat(h, w, CV_8UC1, cv::Scalar(kNone));
    std::deque<std::pair<int, int>> queue;
    cv::Mat dist(h, w, CV_32SC1, cv::Scalar(std::numeric_limits<int>::max()));
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const uint8_t l = tv.view.Label(x, y);
        if (l != kNone) {
          tv.ext_label.at<uint8_t>(y, x) = l;
          dist.at<int>(y, x) = 0;
          queue.push_back({x, y});
        }
      }
    }
    const int band = options.alpha_band_px + 1;
    while (!queue.empty()) {
      const auto [x, y] = queue.front();
      queue.pop_front();
      const int d = dist.at<int>(y, x);
      if (d >= band) continue;
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= w || ny >= h || dist.at<int>(ny, nx) <= d + 1) continue;
        dist.at<int>(ny, nx) = d + 1;
        tv.ext_label.at<uint8_t>(ny, nx) = tv.ext_label.at<uint8_t>(y, x);
        queue.push_back({nx, ny});
      }
    }
    tv.box = cv::boundingRect(tv.ext_label != kNone);
    // Boundary band between connected parts (not across occlusion edges): for each pixel the part
    // on the other side of the nearest such boundary and the distance to it.
    tv.band_other = cv::Mat(h, w, CV_8UC1, cv::Scalar(kNone));
    tv.band_dist = cv::Mat(h, w, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
    const int B = options.boundary_blend_px;
    if (B > 0) {
      struct Seed { int x, y; uint8_t a, b; };
      std::vector<Seed> seeds;
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const uint8_t a = tv.view.Label(x, y);
          if (a == kNone) continue;
          for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}}) {
            const int nx = x + dx, ny = y + dy;
            if (nx >= w || ny >= h) continue;
            const uint8_t b = tv.view.Label(nx, ny);
            if (b == kNone || b == a || !connected[a][b]) continue;
            if (std::abs(tv.view.Depth(nx, ny) - tv.view.Depth(x, y)) > options.depth_edge_m) continue;
            seeds.push_back({x, y, a, b});
            seeds.push_back({nx, ny, b, a});
          }
        }
      }
      // Brute force over the band around each seed (bands are a few pixels wide).
      for (const Seed& s : seeds) {
        for (int y = std::max(0, s.y - B); y <= std::min(h - 1, s.y + B); ++y) {
          for (int x = std::max(0, s.x - B); x <= std::min(w - 1, s.x + B); ++x) {
            const uint8_t l = tv.ext_label.at<uint8_t>(y, x);
            uint8_t other;
            if (l == s.a) other = s.b;
            else if (l == s.b) other = s.a;
            else continue;
            // Distance to the boundary between the seed pixel and its neighbour (half a pixel).
            const float d = std::hypot(static_cast<float>(x - s.x), static_cast<float>(y - s.y)) + (l == s.a ? 0.5f : -0.5f);
            float& best = tv.band_dist.at<float>(y, x);
            const float dd = std::max(0.0f, d);
            if (dd < best && dd <= B) {
              best = dd;
              tv.band_other.at<uint8_t>(y, x) = other;
            }
          }
        }
      }
    }
    // Constraint vertices: projection and visibility.
    tv.vertex_pixel.assign(actor->mesh.num_vertices(), Vec2d::Zero());
    tv.vertex_visible.assign(actor->mesh.num_vertices(), 0);
    for (const std::vector<int>& part : constraints) {
      for (int v : part) tv.vertex_visible[v] = VisibleVertex(tv.view, *actor, v, &tv.vertex_pixel[v]);
    }
    return tv;
  }

  // Warps `source` into the target over the pixels of `want` (CV_8UC1).
  WarpOut Warp(const TargetView& tv, const SourceView& sv, const cv::Mat& want) const {
    const int w = tv.view.width, h = tv.view.height;
    WarpOut out;
    out.bgr = cv::Mat::zeros(h, w, CV_8UC3);
    out.valid = cv::Mat::zeros(h, w, CV_8UC1);
    out.alpha = cv::Mat::zeros(h, w, CV_8UC1);
    out.ghost = cv::Mat::zeros(h, w, CV_8UC1);
    // Per part, the bounding box of its domain: the part's pixels plus the band pixels of
    // connected neighbours. Maps are computed over that box only.
    std::array<cv::Rect, kNumBodyParts> boxes;
    {
      std::array<int, kNumBodyParts> x0, y0, x1, y1;
      x0.fill(w), y0.fill(h), x1.fill(-1), y1.fill(-1);
      auto grow = [&](int k, int x, int y) {
        x0[k] = std::min(x0[k], x), x1[k] = std::max(x1[k], x);
        y0[k] = std::min(y0[k], y), y1[k] = std::max(y1[k], y);
      };
      for (int y = tv.box.y; y < tv.box.y + tv.box.height; ++y) {
        const uint8_t* wa = want.ptr<uint8_t>(y);
        const uint8_t* el = tv.ext_label.ptr<uint8_t>(y);
        const uint8_t* bo = tv.band_other.ptr<uint8_t>(y);
        for (int x = tv.box.x; x < tv.box.x + tv.box.width; ++x) {
          if (!wa[x] || el[x] == kNone) continue;
          grow(el[x], x, y);
          if (bo[x] != kNone) grow(bo[x], x, y);
        }
      }
      for (int k = 0; k < kNumBodyParts; ++k) {
        if (x1[k] >= 0) boxes[k] = cv::Rect(x0[k], y0[k], x1[k] - x0[k] + 1, y1[k] - y0[k] + 1);
      }
    }
    // Deformers per part, in box coordinates (p shifted by the box origin; q stays in the source).
    std::array<std::unique_ptr<MlsDeformer>, kNumBodyParts> deformers;
    std::array<cv::Mat, kNumBodyParts> maps;
    for (int k = 0; k < kNumBodyParts; ++k) {
      if (boxes[k].empty()) continue;
      const Vec2d origin(boxes[k].x, boxes[k].y);
      std::vector<Vec2d> p, q;
      for (int v : constraints[k]) {
        if (!tv.vertex_visible[v]) continue;
        Vec2d qs;
        if (!VisibleVertex(sv.view, *actor, v, &qs)) continue;
        p.push_back(tv.vertex_pixel[v] - origin);
        q.push_back(qs);
      }
      if (p.size() < 3) continue;
      deformers[k] = std::make_unique<MlsDeformer>(options.mls, std::move(p), std::move(q));
      const cv::Rect& r = boxes[k];
      cv::Mat domain = cv::Mat::zeros(r.size(), CV_8UC1), exact = cv::Mat::zeros(r.size(), CV_8UC1);
      for (int y = 0; y < r.height; ++y) {
        const uint8_t* wa = want.ptr<uint8_t>(r.y + y) + r.x;
        const uint8_t* el = tv.ext_label.ptr<uint8_t>(r.y + y) + r.x;
        const uint8_t* bo = tv.band_other.ptr<uint8_t>(r.y + y) + r.x;
        uint8_t* d = domain.ptr<uint8_t>(y);
        uint8_t* e = exact.ptr<uint8_t>(y);
        for (int x = 0; x < r.width; ++x) {
          if (!wa[x]) continue;
          if (el[x] == k) {
            d[x] = 255;
            if (bo[x] != kNone) e[x] = 255;
          } else if (bo[x] == k && el[x] != kNone) {
            d[x] = 255, e[x] = 255;
          }
        }
      }
      MlsBackwardMap(*deformers[k], r.size(), domain, exact, &maps[k]);
    }
    auto map_at = [&](int k, int x, int y) {
      return maps[k].at<cv::Vec2f>(y - boxes[k].y, x - boxes[k].x);
    };
    const float B = static_cast<float>(std::max(1, options.boundary_blend_px));
    const double surface_tol = options.surface_px == 0 ? 0 : std::max(1.0, options.surface_px * sv.view.width / 1296.0);
    for (int y = tv.box.y; y < tv.box.y + tv.box.height; ++y) {
      const uint8_t* wa = want.ptr<uint8_t>(y);
      const uint8_t* el = tv.ext_label.ptr<uint8_t>(y);
      const uint8_t* bo = tv.band_other.ptr<uint8_t>(y);
      const float* bd = tv.band_dist.ptr<float>(y);
      for (int x = tv.box.x; x < tv.box.x + tv.box.width; ++x) {
        if (!wa[x] || el[x] == kNone) continue;
        const int k = el[x];
        if (!deformers[k] || maps[k].empty()) continue;
        cv::Vec2f src = map_at(k, x, y);
        const int j = bo[x];
        const bool blend = j != kNone && deformers[j] && !maps[j].empty();
        if (blend) {
          const float own = 0.5f + 0.5f * std::min(1.0f, bd[x] / B);
          const cv::Vec2f other = map_at(j, x, y);
          if (other[0] >= 0) src = own * src + (1 - own) * other;
        }
        if (src[0] < 0 || src[1] < 0 || src[0] > sv.view.width - 1 || src[1] > sv.view.height - 1) continue;
        const int sx = static_cast<int>(std::lround(src[0])), sy = static_cast<int>(std::lround(src[1]));
        const uint8_t sl = sv.view.Label(sx, sy);
        const bool own_part = sl == k || (j != kNone && sl == j);
        // Outside the query mesh's silhouette (the alpha band) the actor shows only what the mesh
        // lacks: source pixels of the mask beyond the source mesh (hair, loose cloth). A sample of
        // the source mesh there is surface the query's coverage already accounts for; it gives
        // colour to the silhouette's partly covered pixels, not alpha.
        const bool outside = tv.silhouette.at<uint8_t>(y, x) == 0;
        const bool beyond = outside && sl == kNone;
        if (!own_part && !beyond) continue;  // another part (or background) there
        if (sv.ghost.at<uint8_t>(sy, sx)) {
          ++out.ghost_pixels;
          out.ghost.at<uint8_t>(y, x) = 255;
          continue;
        }
        if (sv.mask.at<uint8_t>(sy, sx) == 0) continue;
        if (surface_tol > 0 && !SurfaceSeen(tv, sv, x, y, src, surface_tol)) {
          ++out.hidden_pixels;
          continue;
        }
        out.bgr.at<cv::Vec3b>(y, x) = SampleBilinear(sv.image, src[0], src[1]);
        if (lighting.valid()) {
          const int f = tv.view.buffers.face_id[y * w + x];
          if (f >= 0) out.bgr.at<cv::Vec3b>(y, x) = ApplyGain(out.bgr.at<cv::Vec3b>(y, x), RelightGain(tv, sv.view.irradiance, sv.camera, x, y));
        }
        out.alpha.at<uint8_t>(y, x) =
            outside && !beyond ? 0 : cv::saturate_cast<uint8_t>(SampleBilinear1(sv.mask, src[0], src[1]));
        out.valid.at<uint8_t>(y, x) = 255;
      }
    }
    return out;
  }

  // Per vertex of a posed view, the lighting's irradiance (with the main light's visibility when
  // the model has a self-shadow term); empty without a lighting model.
  std::vector<Vec3f> VertexIrradiance(const MeshView& view) const {
    if (!lighting.valid()) return {};
    std::vector<float> visibility;
    if (lighting.has_shadow_term())
      visibility = VertexLightVisibility(shadow_caster, view.positions, view.normals, lighting.to_light());
    std::vector<Vec3f> irradiance(view.normals.size());
    for (size_t v = 0; v < irradiance.size(); ++v)
      irradiance[v] = lighting.Irradiance(view.normals[v], visibility.empty() ? 1.0f : visibility[v], LightingPart(*actor, static_cast<int>(v)));
    return irradiance;
  }

  // Relighting gain of target pixel (x, y) (on the query mesh) for a colour copied from a source
  // seen by database camera `camera`: the irradiance of its surface point in the target pose over
  // that in the source's (per-vertex irradiances, interpolated over the pixel's facet).
  Vec3f RelightGain(const TargetView& tv, const std::vector<Vec3f>& source_irradiance, int camera, int x, int y) const {
    return lighting.GainOf(InterpolateAt(tv, tv.view.irradiance, x, y), InterpolateAt(tv, source_irradiance, x, y), camera,
                           static_cast<float>(options.relight_max_gain));
  }

  // A per-vertex value at target pixel (x, y) (on the query mesh), interpolated over its facet.
  Vec3f InterpolateAt(const TargetView& tv, const std::vector<Vec3f>& values, int x, int y) const {
    const int i = y * tv.view.width + x;
    const Vec3i& face = actor->mesh.faces[tv.view.buffers.face_id[i]];
    const Vec2f& b = tv.view.buffers.barycentrics[i];
    return (1 - b.x() - b.y()) * values[face[0]] + b.x() * values[face[1]] + b.y() * values[face[2]];
  }

  // Share of the target's head pixels that show face facets.
  double FaceShare(const TargetView& tv) const {
    if (options.head_face_share <= 0) return 1;
    int head = 0, face = 0;
    for (size_t i = 0; i < tv.view.buffers.face_id.size(); ++i) {
      const int f = tv.view.buffers.face_id[i];
      if (f < 0 || actor->face_parts[f] != static_cast<uint8_t>(BodyPart::kHead)) continue;
      ++head;
      face += is_face_facet[f];
    }
    return head == 0 ? 0 : static_cast<double>(face) / head;
  }

  // Whether the target's surface point at pixel (x, y) is visible in the source and projects within
  // `tolerance` pixels of `src`, where the warp samples. Pixels outside the query mesh pass.
  bool SurfaceSeen(const TargetView& tv, const SourceView& sv, int x, int y, const cv::Vec2f& src,
                   double tolerance) const {
    const int i = y * tv.view.width + x;
    const int f = tv.view.buffers.face_id[i];
    if (f < 0) return true;
    const Vec2f& b = tv.view.buffers.barycentrics[i];
    const Vec3i& face = actor->mesh.faces[f];
    const Vec3f p = (1 - b.x() - b.y()) * sv.view.positions[face[0]] + b.x() * sv.view.positions[face[1]] +
                    b.y() * sv.view.positions[face[2]];
    // Undistorted, as the rasterizer and the warp's constraints (VisibleVertex) project.
    const Vec3d pc = sv.view.camera.cam_from_world * p.cast<double>();
    const double z = pc.z();
    if (!(z > 1e-9)) return false;
    const Vec2d e = sv.view.camera.ProjectUndistortedCam(pc);
    if (std::abs(e.x() - src[0]) > tolerance || std::abs(e.y() - src[1]) > tolerance) return false;
    const int ex = static_cast<int>(std::lround(e.x())), ey = static_cast<int>(std::lround(e.y()));
    if (ex < 0 || ey < 0 || ex >= sv.view.width || ey >= sv.view.height) return false;
    return z <= sv.view.Depth(ex, ey) + options.surface_depth_m;
  }

  // F_static for the target: every silhouette pixel's surface point on the first database frame,
  // sampled in the cameras that saw its facet (see the constructor) and see the point itself
  // inside their eroded mask: the first `static_vote` of those outside deghosting's band vote, and
  // the sample nearest the others in colour (relit, the medoid) is taken. One camera whose tracking
  // error puts the point on other texture (the torso beside an arm, the sleeve's edge) is outvoted
  // by two that agree; with fewer than three, the best-ranked camera's. Where every camera has the
  // point in the band, the one where it lies furthest from an occlusion edge.
  cv::Mat RenderStatic(const TargetView& tv, cv::Mat* valid) const {
    const int w = tv.view.width, h = tv.view.height;
    cv::Mat out = cv::Mat::zeros(h, w, CV_8UC3);
    *valid = cv::Mat::zeros(h, w, CV_8UC1);
    cv::Mat missing = cv::Mat::zeros(h, w, CV_8UC1);
    const int votes = options.static_vote;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const int i = y * w + x;
        const int f = tv.view.buffers.face_id[i];
        if (f < 0) continue;
        const Vec2f& b = tv.view.buffers.barycentrics[i];
        const Vec3i& face = actor->mesh.faces[f];
        const Vec3f p = (1 - b.x() - b.y()) * static_positions[face[0]] + b.x() * static_positions[face[1]] +
                        b.y() * static_positions[face[2]];
        const int8_t* ranked = static_cameras.data() + static_cast<size_t>(f) * static_ranks;
        // Where camera `cam` sees the point inside `masks`' mask (not hidden): its image position.
        auto seen = [&](int cam, const std::vector<cv::Mat>& masks, Vec2d* px) {
          const Vec3d pc = cameras[cam].cam_from_world * p.cast<double>();
          *px = cameras[cam].ProjectUndistortedCam(pc);
          if (!(px->x() >= 0 && px->y() >= 0 && px->x() <= cameras[cam].width - 1 && px->y() <= cameras[cam].height - 1))
            return false;
          const int sx = static_cast<int>(std::lround(px->x())), sy = static_cast<int>(std::lround(px->y()));
          if (!masks[cam].at<uint8_t>(sy, sx)) return false;
          return pc.z() <= static_depth[cam][sy * cameras[cam].width + sx] + options.surface_depth_m;
        };
        const Vec3f e_target = lighting.valid() ? InterpolateAt(tv, tv.view.irradiance, x, y) : Vec3f::Ones();
        const Vec3f e_source = lighting.valid() ? InterpolateAt(tv, static_irradiance, x, y) : Vec3f::Ones();
        auto sample = [&](int cam, const Vec2d& px) {
          const cv::Vec3b c = SampleBilinear(static_images[cam], static_cast<float>(px.x()), static_cast<float>(px.y()));
          if (!lighting.valid()) return c;
          return ApplyGain(c, lighting.GainOf(e_target, e_source, cam, static_cast<float>(options.relight_max_gain)));
        };
        std::array<cv::Vec3b, kMaxStaticVote> colours;
        int n = 0;
        Vec2d px;
        for (int k = 0; k < static_ranks && ranked[k] >= 0 && n < votes; ++k) {
          if (seen(ranked[k], static_clean, &px)) colours[n++] = sample(ranked[k], px);
        }
        if (n > 0) {
          out.at<cv::Vec3b>(y, x) = colours[n >= 3 ? MedoidIndex(colours.data(), n) : 0];
          valid->at<uint8_t>(y, x) = 255;
          continue;
        }
        // Every camera that sees it has it near an occlusion edge: the one where it is furthest.
        int c = -1;
        float best_distance = -1;
        Vec2d best_px;
        for (int k = 0; k < static_ranks && ranked[k] >= 0; ++k) {
          if (!seen(ranked[k], static_masks, &px)) continue;
          const int sx = static_cast<int>(std::lround(px.x())), sy = static_cast<int>(std::lround(px.y()));
          const float d = static_edge_distance[ranked[k]].at<float>(sy, sx);
          if (d > best_distance) best_distance = d, best_px = px, c = ranked[k];
        }
        if (c < 0) {
          missing.at<uint8_t>(y, x) = 255;
          continue;
        }
        out.at<cv::Vec3b>(y, x) = sample(c, best_px);
        valid->at<uint8_t>(y, x) = 255;
      }
    }
    // Facets no camera saw (occluded in every view of the first frame): the colour of the nearest
    // sampled pixel of the same body part, not of another part beside or in front of it (before,
    // of any part: static +0.14 dB on 02_07, +0.32 dB on 131_01 with it). (Inpainting would also
    // draw from the black outside the silhouette.)
    if (cv::countNonZero(missing) > 0 && cv::countNonZero(*valid) > 0) {
      // Inside the silhouette (where valid and missing pixels are) ext_label is the facets' part.
      const cv::Rect box = cv::boundingRect(missing | *valid);
      cv::Mat crop = out(box);
      FillFromNearestOfSameLabel((*valid)(box), missing(box), tv.ext_label(box), &crop);
      cv::bitwise_or(*valid, missing, *valid);
    }
    return out;
  }

  // Soft ground shadows of the query mesh from several lights around the main light direction,
  // at the target's resolution: the penumbra is the lights' spread alone. (Rendered at half
  // resolution and blurred, they were softer and fainter than a studio's key light casts: 131_01
  // full 26.61 -> 26.73 dB, tDE 7.161 -> 7.034 at full resolution, best-frame 24.74 -> 24.82,
  // 9.664 -> 9.535; the background's share of tDE 0.44 -> 0.33.)
  cv::Mat ShadowMap(const TargetView& tv) const {
    const int w = tv.view.width, h = tv.view.height;
    cv::Mat shadow = cv::Mat::zeros(h, w, CV_32FC1);
    const int lights = options.shadow_lights;
    if (lights == 0) return shadow;
    const Camera& camera = tv.view.camera;
    const ShadowCaster& caster = shadow_caster;
    const std::vector<Vec3f> posed = PosedCaster(caster, tv.view.positions);
    std::vector<Vec3f> flat(posed.size());
    RasterBuffers buffers;
    RasterOptions raster;
    raster.compute_labels = false;
    raster.compute_coverage = false;
    // A floor point is in shadow where the flattened caster covers it; for a closed surface either
    // half of the flattened faces (seen from above, those facing toward or away from the light)
    // covers the same floor, so the other half is culled (with the full mesh as the caster, the
    // sample actor's frames were identical with and without culling).
    raster.cull_back_faces = true;
    // Lights spread over a disk of directions around the main light (golden-angle spiral).
    const Vec3d d = options.shadow_light_dir.normalized();
    const Vec3d u = d.cross(Vec3d::UnitY()).norm() > 1e-6 ? d.cross(Vec3d::UnitY()).normalized() : Vec3d::UnitX();
    const Vec3d v = d.cross(u);
    const double spread = std::tan(options.shadow_spread_deg * M_PI / 180);
    for (int l = 0; l < lights; ++l) {
      const double r = spread * std::sqrt((l + 0.5) / lights), theta = 2.399963229728653 * l;
      Vec3d toward_light = (d + r * (std::cos(theta) * u + std::sin(theta) * v)).normalized();
      if (toward_light.y() < 0.05) toward_light = d;  // never a light at or below the horizon
      const Vec3f toward_floor = (-toward_light).cast<float>();
      for (size_t i = 0; i < flat.size(); ++i) {
        const Vec3f& p = posed[i];
        const float floor = static_cast<float>(options.floor_y);
        const float s = std::max(0.0f, p.y() - floor) / -toward_floor.y();
        flat[i] = p + s * toward_floor;
        flat[i].y() = floor + 0.001f;
      }
      Rasterize(raster, camera, flat, caster.faces, {}, &buffers);
      // Only the box the flattened caster projects into can be covered.
      const cv::Rect box = ProjectedBox(camera, flat);
      for (int y = box.y; y < box.y + box.height; ++y) {
        float* row = shadow.ptr<float>(y);
        const int32_t* face = buffers.face_id.data() + static_cast<size_t>(y) * w;
        for (int x = box.x; x < box.x + box.width; ++x) row[x] += face[x] >= 0 ? 1.0f / lights : 0.0f;
      }
    }
    return shadow;
  }

  // The body: match, averaged with the alternates (other database frames) where they have the
  // pixel too and filled by them where it has none, then the other cameras into what is missing
  // (colour-adjusted).
  void SynthesizeBody(const TargetView& tv, const SourceRef& match, const std::vector<SourceRef>& others,
                      const cv::Mat& want, cv::Mat* acc, cv::Mat* valid, cv::Mat* alpha, FrameSynthStats* stats,
                      cv::Mat* debug_sources, int* ghosts, const std::string& label,
                      cv::Mat* ghost_mask = nullptr, const WarpOut* match_warp = nullptr,
                      const std::vector<WarpOut>& alternates = {}) const {
    // The match's warp over `want`, unless the caller has it already.
    std::optional<WarpOut> warped;
    if (match_warp == nullptr) warped.emplace(Warp(tv, *LoadSource(match), want));
    const WarpOut& m = match_warp ? *match_warp : *warped;
    if (ghosts) *ghosts += m.ghost_pixels;
    if (ghost_mask) *ghost_mask = m.ghost;
    const cv::Mat take = m.valid & want & ~(*valid);
    m.bgr.copyTo(*acc, take);
    m.alpha.copyTo(*alpha, take);
    valid->setTo(255, take);
    stats->filled_by.push_back({label + ":match", cv::countNonZero(take)});
    if (debug_sources) debug_sources->setTo(cv::Scalar(60, 180, 60), take);
    if (!alternates.empty()) AverageAlternates(tv, alternates, want, take, acc, valid, alpha, stats, debug_sources, label);
    const int cams = std::min<int>(options.max_fill_cameras, static_cast<int>(others.size()));
    const int enough = std::max(16, cv::countNonZero(tv.silhouette) / 500);
    for (int o = 0; o < cams; ++o) {
      cv::Mat holes = want & tv.silhouette & ~(*valid);
      // A few scattered pixels are left to F_static: another camera costs a render and a warp.
      if (cv::countNonZero(holes) < enough) break;
      cv::Mat ring_area;
      cv::dilate(holes, ring_area, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(13, 13)));
      ring_area &= tv.silhouette;
      WarpOut warp = Warp(tv, *LoadSource(others[o]), ring_area);
      cv::Mat fill = warp.valid & holes;
      if (cv::countNonZero(fill) == 0) continue;
      if (options.color_adjust) {
        const cv::Mat overlap = warp.valid & *valid & ring_area;
        const ColorFitSummary fit = FitColorTransform(options.color_fit, warp.bgr, *acc, overlap);
        if (fit.fitted) fit.transform.ApplyInPlace(fill, &warp.bgr);
        Json j = fit.ToJson();
        j["source"] = fmt::format("{}:camera{}", label, others[o].camera);
        stats->color_fits.push_back(j);
      }
      warp.bgr.copyTo(*acc, fill);
      warp.alpha.copyTo(*alpha, fill);
      valid->setTo(255, fill);
      stats->filled_by.push_back({fmt::format("{}:camera{}", label, others[o].camera), cv::countNonZero(fill)});
      if (debug_sources) {
        const int hue = (o * 37 + 20) % 180;
        cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, 200, 220)), bgr;
        cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
        debug_sources->setTo(bgr.at<cv::Vec3b>(0, 0), fill);
      }
    }
  }

  // The alternates' warps (relit like every warp). Where the match filled a pixel (`matched`),
  // its colour and those of the alternates that have the pixel are combined; where nothing has
  // filled it yet, those of the alternates. Two colours are averaged; three or more are weighted by
  // their distance d (RMS over the channels) to their medoid, exp(-d^2 / (2 sigma^2)), so a source
  // whose warp put other texture there counts little. Colours only at the query mesh's covered
  // pixels; in the band outside the silhouette the alternates vote on the match's alpha (below).
  void AverageAlternates(const TargetView& tv, const std::vector<WarpOut>& warps, const cv::Mat& want,
                         const cv::Mat& matched, cv::Mat* acc, cv::Mat* valid, cv::Mat* alpha,
                         FrameSynthStats* stats, cv::Mat* debug_sources, const std::string& label) const {
    const cv::Mat region = want & (tv.coverage > 0);
    const float inv_two_sigma_sq = 1.0f / (2.0f * kAlternateSigma * kAlternateSigma);
    std::vector<cv::Vec3f> colours;
    int averaged = 0, filled = 0;
    for (int y = tv.box.y; y < tv.box.y + tv.box.height; ++y) {
      const uint8_t* in = region.ptr<uint8_t>(y);
      const uint8_t* mt = matched.ptr<uint8_t>(y);
      uint8_t* va = valid->ptr<uint8_t>(y);
      uint8_t* al = alpha->ptr<uint8_t>(y);
      cv::Vec3b* out = acc->ptr<cv::Vec3b>(y);
      for (int x = tv.box.x; x < tv.box.x + tv.box.width; ++x) {
        if (!in[x] || (va[x] && !mt[x])) continue;  // not wanted, or filled before the match (head)
        colours.clear();
        if (mt[x]) colours.emplace_back(out[x][0], out[x][1], out[x][2]);
        int first = -1;
        for (size_t k = 0; k < warps.size(); ++k) {
          if (!warps[k].valid.at<uint8_t>(y, x)) continue;
          const cv::Vec3b& c = warps[k].bgr.at<cv::Vec3b>(y, x);
          colours.emplace_back(c[0], c[1], c[2]);
          if (first < 0) first = static_cast<int>(k);
        }
        if (first < 0) continue;
        out[x] = CombineColours(colours, inv_two_sigma_sq);
        if (mt[x]) {
          ++averaged;
        } else {
          al[x] = warps[first].alpha.at<uint8_t>(y, x);
          va[x] = 255;
          ++filled;
          if (debug_sources) debug_sources->at<cv::Vec3b>(y, x) = kAlternateDebugColour;
        }
      }
    }
    // The alpha band: outside the silhouette the match's warp shows its mask where it reaches
    // beyond its own mesh. What the mesh lacks (hair, loose cloth) shows so in every source; a
    // source's tracking error spills only in that source (fingers beside fingers). So alpha
    // there is the median of the match's and the alternates' warped masks (0 where an
    // alternate has no sample; two: their mean).
    std::vector<int> band;
    for (int y = tv.box.y; y < tv.box.y + tv.box.height; ++y) {
      const uint8_t* wa = want.ptr<uint8_t>(y);
      const uint8_t* si = tv.silhouette.ptr<uint8_t>(y);
      const uint8_t* mt = matched.ptr<uint8_t>(y);
      uint8_t* al = alpha->ptr<uint8_t>(y);
      for (int x = tv.box.x; x < tv.box.x + tv.box.width; ++x) {
        if (!wa[x] || si[x] || !mt[x] || al[x] == 0) continue;
        band.assign(1, al[x]);
        for (const WarpOut& wv : warps) band.push_back(wv.valid.at<uint8_t>(y, x) ? wv.alpha.at<uint8_t>(y, x) : 0);
        std::sort(band.begin(), band.end());
        const size_t n = band.size();
        al[x] = static_cast<uint8_t>(n % 2 ? band[n / 2] : (band[n / 2 - 1] + band[n / 2] + 1) / 2);
      }
    }
    stats->alternate_pixels += averaged;
    stats->filled_by.push_back({label + ":alternates", filled});
  }

  // Warp of the match alone (no filling), for colour matching of runs.
  ColorTransform RunColorTransform(int run_start) const {
    {
      std::lock_guard lock(cache_mutex);
      auto it = run_color.find(run_start);
      if (it != run_color.end()) return it->second;
    }
    ColorTransform transform;
    const PlanFrame& now = (*frames)[run_start];
    const PlanFrame& before = (*frames)[run_start - 1];
    const TargetView tv = PrepareTarget(run_start);
    const WarpOut a = Warp(tv, *LoadSource(now.match), tv.silhouette);
    const WarpOut b = Warp(tv, *LoadSource(before.match), tv.silhouette);
    const cv::Mat overlap = a.valid & b.valid;
    const ColorFitSummary fit = FitColorTransform(options.color_fit, a.bgr, b.bgr, overlap);
    if (fit.fitted) transform = fit.transform;
    std::lock_guard lock(cache_mutex);
    run_color[run_start] = transform;
    return transform;
  }
};

Synthesizer::Synthesizer(const SynthOptions& options, const Database& database, const Actor& actor, const Json& plan,
                         const QueryEvaluation& query, std::filesystem::path query_source,
                         const std::string& plan_source)
    : options_(options), impl_(std::make_unique<Impl>()) {
  options.Check();
  frames_ = ParsePlanFrames(plan, database, plan_source);
  options_.temporal_filter.num_frames = static_cast<int>(frames_.size());
  if (static_cast<int>(query.frames.size()) != static_cast<int>(frames_.size()))
    throw InputError(query_source.string(), "",
                     fmt::format("the query has {} frames, the plan {}: not the plan's query", query.frames.size(),
                                 frames_.size()));
  if (actor.mesh.num_faces() != database.num_facets())
    throw InputError(database.folder().string(), "",
                     fmt::format("the actor has {} facets, the database {}", actor.mesh.num_faces(), database.num_facets()));
  Impl& impl = *impl_;
  impl.database = &database;
  impl.actor = &actor;
  impl.options = options;
  impl.query_frames = query.frames;
  impl.frames = &frames_;
  impl.cameras = database.Cameras();
  impl.closed_faces = ClosedSurfaceFaces(actor.mesh);
  impl.source_cache = std::make_unique<LruCache<SourceRef, SourceView>>(static_cast<size_t>(options.source_cache_mb) << 20);
  impl.constraints = ConstraintVertices(actor, options.constraints_per_part);
  impl.shadow_caster = MakeShadowCaster(actor, kShadowCasterCellM);
  impl.is_face_facet.assign(actor.mesh.num_faces(), 0);
  for (int f : actor.face_faces) impl.is_face_facet[f] = 1;
  for (const auto& [a, b] : ConnectedBodyParts()) {
    impl.connected[static_cast<int>(a)][static_cast<int>(b)] = true;
    impl.connected[static_cast<int>(b)][static_cast<int>(a)] = true;
  }
  // F_static from the first frame of the first sequence.
  const std::vector<SequenceInfo> sequences = database.Sequences();
  if (sequences.empty()) throw InputError(database.folder().string(), "", "the database has no sequences");
  if (options.relight) {
    impl.lighting =
        DatabaseLighting(database, actor, impl.connected, options, impl.closed_faces, impl.shadow_caster, &impl.lighting_summary);
  }
  impl.lighting_summary["relight"] = impl.lighting.valid();
  const SequenceInfo& first = sequences.front();
  const std::optional<FramePose> pose = database.LoadFramePose(first.id, 0, PoseKind::kTracked);
  if (!pose) throw InputError(database.folder().string(), "", "the first frame has no tracked pose");
  const int num_faces = actor.mesh.num_faces();
  std::vector<int> best_count(num_faces, 0);
  // Facets smaller than a pixel (fingertips, at 648x486) own no pixel centre in any camera. They
  // take the camera that sees their centroid (on its z-buffer) most frontally; before, their
  // pixels were inpainted from the surroundings, which drew in the black outside the silhouette.
  std::vector<float> best_cosine(num_faces, 0.0f);
  std::vector<int> frontal_camera(num_faces, -1);
  const int num_cameras = database.NumCameras();
  std::vector<int> counts(static_cast<size_t>(num_faces) * num_cameras, 0);
  for (int c = 0; c < num_cameras; ++c) {
    const MeshView view = RenderMesh(actor, pose->pose, impl.cameras[c], 1, false, &impl.closed_faces);
    if (c == 0) {
      impl.static_positions = view.positions;
      impl.static_irradiance = impl.VertexIrradiance(view);
    }
    // Pixel centres near the view's depth and part-label discontinuities (deghosting's band) count
    // a quarter: with the tracking error the real arm in the image may lie over the torso facets
    // beside it (131_01: skin-coloured dots on the shirt; static +0.18 dB, full +0.06 dB). Not
    // counting them at all cost full 0.04-0.05 dB on three of the four results setups. Sampling
    // (RenderStatic) takes a band pixel only where no camera sees the point outside its band.
    const cv::Mat edges = OcclusionEdges(view, impl.connected, options.depth_edge_m);
    const cv::Mat ghost = options.deghost_px > 0 ? MorphDisc(edges, DeghostRadius(options.deghost_px, view.width))
                                                 : cv::Mat::zeros(view.height, view.width, CV_8UC1);
    constexpr int kClean = 4, kNearEdge = 1;
    // Only pixels inside the view's mask, eroded as the warps erode it, count and are sampled:
    // the silhouette's rim mixes the actor with the studio's backdrop (131_01, static mode:
    // +4 to +8 levels too bright within 1 px of the silhouette).
    const cv::Mat raw_mask = database.ReadMask(first.id, 0, c);
    if (raw_mask.size() != cv::Size(view.width, view.height)) {
      throw InputError(database.folder().string(), "",
                       fmt::format("the first frame's mask of camera {} is {}x{}, the camera {}x{}", c, raw_mask.cols,
                                   raw_mask.rows, view.width, view.height));
    }
    const cv::Mat mask = ErodedSourceMask(raw_mask, options.mask_erode_px);
    for (size_t i = 0; i < view.buffers.face_id.size(); ++i) {
      const int id = view.buffers.face_id[i];
      if (id >= 0 && mask.data[i]) counts[static_cast<size_t>(id) * num_cameras + c] += ghost.data[i] ? kNearEdge : kClean;
    }
    impl.static_masks.push_back(mask);
    impl.static_clean.push_back(mask & ~ghost);
    cv::Mat edge_distance;
    cv::distanceTransform(~MorphDisc(edges, 1), edge_distance, cv::DIST_L2, 3);
    impl.static_edge_distance.push_back(edge_distance);
    impl.static_depth.push_back(view.buffers.depth);
    const Vec3f eye = view.camera.CenterInWorld().cast<float>();
    for (int f = 0; f < num_faces; ++f) {
      best_count[f] = std::max(best_count[f], counts[static_cast<size_t>(f) * num_cameras + c]);
      if (best_count[f] > 0) continue;
      const Vec3i& face = actor.mesh.faces[f];
      const Vec3f& a = view.positions[face[0]];
      const Vec3f& b = view.positions[face[1]];
      const Vec3f& d = view.positions[face[2]];
      const Vec3f centroid = (a + b + d) / 3.0f;
      const float cosine = (b - a).cross(d - a).normalized().dot((eye - centroid).normalized());
      if (!(cosine > best_cosine[f]) || !CentroidVisible(view, centroid)) continue;
      best_cosine[f] = cosine;
      frontal_camera[f] = c;
    }
    impl.static_images.push_back(database.ReadImage(first.id, 0, c));
  }
  // Each facet's cameras by how much of it they saw (ties: the lower index), else the frontal one.
  impl.static_ranks = num_cameras;
  impl.static_cameras.assign(counts.size(), -1);
  std::vector<int> order(num_cameras);
  for (int f = 0; f < num_faces; ++f) {
    const int* count = counts.data() + static_cast<size_t>(f) * num_cameras;
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return count[a] > count[b]; });
    int8_t* ranked = impl.static_cameras.data() + static_cast<size_t>(f) * num_cameras;
    int n = 0;
    for (int c : order) {
      if (count[c] > 0) ranked[n++] = static_cast<int8_t>(c);
    }
    if (n == 0 && frontal_camera[f] >= 0) ranked[0] = static_cast<int8_t>(frontal_camera[f]);
  }
}

Synthesizer::~Synthesizer() = default;

const Camera& Synthesizer::target_camera(int t) const { return impl_->query_frames[t].camera; }

FrameSynthResult Synthesizer::SynthesizeFrame(int t, const cv::Mat& background) const {
  VBC_CHECK(t >= 0 && t < num_frames());
  const Impl& impl = *impl_;
  const SynthOptions& o = options_;
  const PlanFrame& pf = frames_[t];
  FrameSynthResult result;
  FrameSynthStats& stats = result.stats;
  Timer timer;
  auto stage = [&](const char* name) {
    stats.stage_ms[name] += timer.ElapsedMs();
    timer.Restart();
  };

  TargetView tv = impl.PrepareTarget(t);
  const int w = tv.view.width, h = tv.view.height;
  stats.silhouette_pixels = cv::countNonZero(tv.silhouette);
  stage("target");

  cv::Mat bg;
  if (background.empty()) {
    bg = cv::Mat(h, w, CV_8UC3, cv::Scalar(o.background_color[0], o.background_color[1], o.background_color[2]));
  } else {
    if (background.size() != cv::Size(w, h) || background.type() != CV_8UC3)
      VBC_THROW_INPUT("background {}x{} does not match the target {}x{}", background.cols, background.rows, w, h);
    bg = background.clone();
  }

  cv::Mat acc = cv::Mat::zeros(h, w, CV_8UC3), valid = cv::Mat::zeros(h, w, CV_8UC1);
  // Alpha of the pixels warps fill comes from the warped source masks; F_static pixels keep the
  // query mesh's coverage.
  cv::Mat alpha_warp = tv.coverage.clone();
  cv::Mat debug_sources = o.debug_layers ? cv::Mat::zeros(h, w, CV_8UC3) : cv::Mat();
  cv::Mat want;
  tv.ext_label.copyTo(want);
  want = want != kNone;
  int ghosts = 0;
  cv::Mat ghost_mask = cv::Mat::zeros(h, w, CV_8UC1);

  if (o.mode != SynthMode::kStatic) {
    const bool full = o.mode == SynthMode::kFull;
    const SourceRef match = full ? pf.match : pf.best_frame;
    const std::vector<SourceRef>& others = full ? pf.others : pf.best_frame_others;
    // The match warped over everything it may fill: the head's colour fit and the body share it.
    const WarpOut match_warp = impl.Warp(tv, *impl.LoadSource(match), want);
    // Head first, from its own source (full mode).
    if (full && o.head_source && pf.head && !(*pf.head == match)) {
      const cv::Mat head_want = tv.ext_label == static_cast<uint8_t>(BodyPart::kHead);
      if (cv::countNonZero(head_want) > 0 && impl.FaceShare(tv) >= o.head_face_share) {
        WarpOut head = impl.Warp(tv, *impl.LoadSource(*pf.head), head_want);
        // Keep the head consistent with the body: fit it to the match's warp of the same region.
        if (o.color_adjust) {
          const ColorFitSummary fit =
              FitColorTransform(o.color_fit, head.bgr, match_warp.bgr, head.valid & match_warp.valid);
          if (fit.fitted) fit.transform.ApplyInPlace(head.valid, &head.bgr);
          Json j = fit.ToJson();
          j["source"] = "head";
          stats.color_fits.push_back(j);
        }
        head.bgr.copyTo(acc, head.valid);
        head.alpha.copyTo(alpha_warp, head.valid);
        valid.setTo(255, head.valid);
        stats.filled_by.push_back({"head", cv::countNonZero(head.valid)});
        if (o.debug_layers) debug_sources.setTo(cv::Scalar(200, 80, 200), head.valid);
      }
      stage("head");
    }
    // The alternates, warped once (over the band too, where they vote on alpha): the body and a
    // transition's partner both average with them.
    std::vector<WarpOut> alternates;
    if (full) {
      for (size_t k = 0; k < pf.alternates.size() && static_cast<int>(k) < o.alternates; ++k)
        alternates.push_back(impl.Warp(tv, *impl.LoadSource(pf.alternates[k]), want));
      stage("alternates");
    }
    impl.SynthesizeBody(tv, match, others, want, &acc, &valid, &alpha_warp, &stats,
                        o.debug_layers ? &debug_sources : nullptr, &ghosts, "body", &ghost_mask, &match_warp,
                        alternates);
    stats.ghost_pixels = ghosts;
    stats.hidden_pixels = match_warp.hidden_pixels;
    stage("body");

    // Colour matching of a new run to the previous target frame's source, fading out.
    if (full && o.color_match_sequences && pf.run_start > 0 && t - pf.run_start < o.color_match_frames) {
      const ColorTransform run = impl.RunColorTransform(pf.run_start);
      const double weight = 1.0 - static_cast<double>(t - pf.run_start) / o.color_match_frames;
      ColorTransform faded;
      faded.A = Mat3d::Identity() + weight * (run.A - Mat3d::Identity());
      faded.b = weight * run.b;
      if (!faded.IsIdentity(1e-9)) faded.ApplyInPlace(valid, &acc);
      stage("color_match");
    }

    // Temporal blending in a transition window: the partner sequence, aligned by optical flow.
    if (full && o.temporal_blending && pf.partner && pf.partner_weight > 0) {
      cv::Mat acc2 = cv::Mat::zeros(h, w, CV_8UC3), valid2 = cv::Mat::zeros(h, w, CV_8UC1);
      cv::Mat alpha2 = cv::Mat::zeros(h, w, CV_8UC1);
      std::vector<SourceRef> partner_others;
      // The partner's frame seen by the same cameras, in the same order of closeness.
      std::vector<int> order = {match.camera};
      for (const SourceRef& r : others) order.push_back(r.camera);
      for (int c : order) {
        if (c != pf.partner->camera) partner_others.push_back({pf.partner->sequence_id, pf.partner->frame, c});
      }
      // The partner needs only its main pixels: where it has none the frame keeps its own.
      if (partner_others.size() > 2) partner_others.resize(2);
      FrameSynthStats scratch;
      impl.SynthesizeBody(tv, *pf.partner, partner_others, want, &acc2, &valid2, &alpha2, &scratch, nullptr, nullptr, "partner",
                          nullptr, nullptr, alternates);
      // Both warps follow the query mesh, so they are aligned but for their sources' tracking
      // errors. With --transition-flow (the paper) the partner is first moved onto the frame by
      // optical flow over the actor's box.
      const cv::Rect box = (cv::boundingRect(want) + cv::Size(32, 32) - cv::Point(16, 16)) & cv::Rect(0, 0, w, h);
      if (box.width >= 16 && box.height >= 16) {
        cv::Mat aligned, aligned_valid;
        if (!o.transition_flow) {
          aligned = acc2(box);
          aligned_valid = valid2(box);
        } else {
          cv::Mat g1, g2, flow;
          cv::cvtColor(acc(box), g1, cv::COLOR_BGR2GRAY);
          cv::cvtColor(acc2(box), g2, cv::COLOR_BGR2GRAY);
          cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_FAST);
          dis->calc(g1, g2, flow);
          cv::Mat map(box.size(), CV_32FC2);
          for (int y = 0; y < box.height; ++y) {
            for (int x = 0; x < box.width; ++x) {
              const cv::Vec2f f = flow.at<cv::Vec2f>(y, x);
              map.at<cv::Vec2f>(y, x) = cv::Vec2f(x + f[0], y + f[1]);
            }
          }
          cv::remap(acc2(box), aligned, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
          cv::remap(valid2(box), aligned_valid, map, cv::noArray(), cv::INTER_NEAREST, cv::BORDER_CONSTANT);
        }
        const float wp = static_cast<float>(pf.partner_weight);
        for (int y = 0; y < box.height; ++y) {
          for (int x = 0; x < box.width; ++x) {
            if (!valid.at<uint8_t>(box.y + y, box.x + x) || !aligned_valid.at<uint8_t>(y, x)) continue;
            cv::Vec3b& a = acc.at<cv::Vec3b>(box.y + y, box.x + x);
            const cv::Vec3b& b = aligned.at<cv::Vec3b>(y, x);
            for (int k = 0; k < 3; ++k) a[k] = cv::saturate_cast<uint8_t>((1 - wp) * a[k] + wp * b[k]);
          }
        }
      }
      stats.blended = true;
      stage("temporal_blend");
    }
  }

  // F_static: the whole actor in static mode, the last holes (Poisson) otherwise.
  // Rendered only when something is left to fill.
  // The partly covered pixels just outside the silhouette (the mesh covers less than half of
  // them) that no warp gave a colour take F_static's, so the actor's edge keeps the mesh's
  // coverage there instead of dropping to the background (131_01: a quarter of its pixels
  // covered by one sample of four lost their alpha in full and best-frame mode).
  const cv::Mat holes = tv.silhouette & ~valid;
  const cv::Mat edge_holes = (tv.coverage > 0) & ~tv.silhouette & ~valid;
  cv::Mat static_valid, fstatic;
  if (o.mode == SynthMode::kStatic || cv::countNonZero(holes) > 0 || cv::countNonZero(edge_holes) > 0) {
    fstatic = impl.RenderStatic(tv, &static_valid);
    stats.static_pixels = cv::countNonZero(holes & static_valid);
  }
  if (o.mode != SynthMode::kStatic && !fstatic.empty()) {
    const cv::Mat edge_fill = edge_holes & static_valid;
    fstatic.copyTo(acc, edge_fill);
    valid.setTo(255, edge_fill);
    stats.static_edge_pixels = cv::countNonZero(edge_fill);
  }
  if (o.mode == SynthMode::kStatic) {
    fstatic.copyTo(acc, static_valid);
    valid = static_valid.clone();
  } else if (stats.static_pixels > 0) {
    cv::Mat fill = holes & static_valid;
    if (o.poisson) {
      cv::Mat dest = acc.clone();
      fstatic.copyTo(dest, fill);
      // Destination outside the actor: F_static as well, so the Dirichlet values are surface colours.
      cv::Mat outside = ~valid & static_valid;
      fstatic.copyTo(dest, outside & ~fill);
      // Across an occlusion edge (another part that is not connected, or a depth jump, as
      // deghosting defines them) the warped colours belong to another surface: the ring pixels
      // there are a free boundary, so a hole in the torso beside an arm is not shaded toward the
      // arm's skin.
      cv::Mat free_ring = cv::Mat::zeros(h, w, CV_8UC1);
      const cv::Rect holes_box = cv::boundingRect(fill);
      for (int y = holes_box.y; y < holes_box.y + holes_box.height; ++y) {
        for (int x = holes_box.x; x < holes_box.x + holes_box.width; ++x) {
          if (!fill.at<uint8_t>(y, x)) continue;
          for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= w || ny >= h || fill.at<uint8_t>(ny, nx)) continue;
            if (OcclusionEdge(tv.view, impl.connected, o.depth_edge_m, x, y, nx, ny)) free_ring.at<uint8_t>(ny, nx) = 255;
          }
        }
      }
      cv::Mat blended;
      PoissonBlend(PoissonOptions{}, fstatic, dest, fill, &blended, free_ring);
      blended.copyTo(acc, fill);
    } else {
      fstatic.copyTo(acc, fill);
    }
    valid.setTo(255, fill);
  }
  stats.hole_pixels = cv::countNonZero(tv.silhouette & ~valid);
  stage("static");

  // Alpha: warped source masks in a band around the silhouette (alpha_band_px outside it,
  // alpha_band_inside_px inside), the query mesh's coverage elsewhere.
  cv::Mat alpha = tv.coverage.clone();
  if (o.mode != SynthMode::kStatic && (o.alpha_band_px > 0 || o.alpha_band_inside_px > 0)) {
    auto disc = [](int r) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)); };
    cv::Mat inner = tv.silhouette.clone(), outer = tv.silhouette.clone();
    if (o.alpha_band_inside_px > 0) cv::erode(tv.silhouette, inner, disc(o.alpha_band_inside_px));
    if (o.alpha_band_px > 0) cv::dilate(tv.silhouette, outer, disc(o.alpha_band_px));
    const cv::Mat band = outer & ~inner & valid;
    // Outside the silhouette: the mesh's partial coverage, or more where the sources show what the
    // mesh lacks; inside (alpha_band_inside_px): the warped masks.
    cv::Mat band_alpha = cv::max(alpha_warp, tv.coverage);
    alpha_warp.copyTo(band_alpha, tv.silhouette);
    band_alpha.copyTo(alpha, band);
    alpha.setTo(0, ~outer);
  }
  alpha.setTo(0, ~valid);
  // Pixels the actor should cover but nothing filled: background shows (counted as holes).

  // Shadows and compositing.
  const cv::Mat shadow = impl.ShadowMap(tv);
  result.bgr.create(h, w, CV_8UC3);
  if (temporal_filter_radius() > 0) result.backdrop.create(h, w, CV_8UC3);  // the filter needs it
  for (int y = 0; y < h; ++y) {
    const cv::Vec3b* b = bg.ptr<cv::Vec3b>(y);
    const cv::Vec3b* a = acc.ptr<cv::Vec3b>(y);
    const uint8_t* al = alpha.ptr<uint8_t>(y);
    const uint8_t* va = valid.ptr<uint8_t>(y);
    const float* sh = shadow.ptr<float>(y);
    cv::Vec3b* out = result.bgr.ptr<cv::Vec3b>(y);
    cv::Vec3b* back = result.backdrop.empty() ? nullptr : result.backdrop.ptr<cv::Vec3b>(y);
    for (int x = 0; x < w; ++x) {
      const float dark = 1.0f - static_cast<float>(o.shadow_strength) * sh[x];
      const float av = va[x] ? al[x] / 255.0f : 0.0f;
      for (int c = 0; c < 3; ++c) {
        const float backdrop = dark * b[x][c];  // the background under the shadows
        out[x][c] = cv::saturate_cast<uint8_t>(av * a[x][c] + (1 - av) * backdrop);
        if (back) back[x][c] = cv::saturate_cast<uint8_t>(backdrop);
      }
    }
  }
  result.alpha = alpha;
  if (o.debug_layers) {
    result.debug_sources = debug_sources;
    result.debug_holes = tv.silhouette & ~valid;
    result.debug_ignored = ghost_mask;
  }
  if (temporal_filter_radius() > 0) {
    result.surface =
        std::make_shared<const TargetSurface>(MakeTargetSurface(tv.view.camera, tv.view.positions, &tv.view.buffers,
                                                                &tv.view.irradiance));
  }
  stage("composite");
  return result;
}

const LightingModel& Synthesizer::lighting() const { return impl_->lighting; }
Json Synthesizer::LightingSummary() const { return impl_->lighting_summary; }

Synthesizer::SourceCacheStats Synthesizer::source_cache_stats() const {
  const auto& cache = *impl_->source_cache;
  return {static_cast<int64_t>(cache.misses()), static_cast<int64_t>(cache.hits()), cache.used() / 1048576.0};
}

int Synthesizer::temporal_filter_radius() const {
  return options_.mode == SynthMode::kFull ? options_.temporal_filter.radius : 0;
}

std::vector<int> Synthesizer::TapsOf(int t) const {
  const int radius = temporal_filter_radius();
  std::vector<int> taps;
  for (int s = std::max(0, t - 2 * radius); s <= std::min(num_frames() - 1, t + 2 * radius); ++s) {
    if (options_.temporal_filter.TapWeight(t, s) > 0) taps.push_back(s);
  }
  return taps;
}

std::vector<int> Synthesizer::FramesNeeded(const std::vector<int>& frames) const {
  std::vector<int> needed;
  for (int t : frames) {
    for (int s : TapsOf(t)) needed.push_back(s);
  }
  std::sort(needed.begin(), needed.end());
  needed.erase(std::unique(needed.begin(), needed.end()), needed.end());
  return needed;
}

void Synthesizer::SynthesizeFrames(const std::vector<int>& frames, const std::function<cv::Mat(int)>& background,
                                   const std::function<void(int64_t, FrameSynthResult&&)>& emit) const {
  for (int t : frames) VBC_CHECK(t >= 0 && t < num_frames());
  const int radius = temporal_filter_radius();
  if (radius == 0) {
    ParallelFor(static_cast<int64_t>(frames.size()),
                [&](int64_t k) { emit(k, SynthesizeFrame(frames[k], background(frames[k]))); });
    return;
  }
  // In order of time, in blocks: the unfiltered frames a block's windows need, then the block.
  std::vector<int64_t> order(frames.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int64_t a, int64_t b) { return frames[a] < frames[b]; });
  const size_t block = 24;
  std::map<int, FrameSynthResult> raw;
  const std::vector<Vec3i>& faces = impl_->actor->mesh.faces;
  for (size_t begin = 0; begin < order.size(); begin += block) {
    const size_t end = std::min(order.size(), begin + block);
    std::vector<int> needed;
    for (size_t i = begin; i < end; ++i) {
      for (int s : TapsOf(frames[order[i]])) {
        if (!raw.count(s)) needed.push_back(s);
      }
    }
    std::sort(needed.begin(), needed.end());
    needed.erase(std::unique(needed.begin(), needed.end()), needed.end());
    std::vector<FrameSynthResult> fresh(needed.size());
    ParallelFor(static_cast<int64_t>(needed.size()),
                [&](int64_t j) { fresh[j] = SynthesizeFrame(needed[j], background(needed[j])); });
    for (size_t j = 0; j < needed.size(); ++j) raw.emplace(needed[j], std::move(fresh[j]));

    ParallelFor(static_cast<int64_t>(end - begin), [&](int64_t i) {
      const int64_t k = order[begin + i];
      const int t = frames[k];
      Timer timer;
      auto input = [&](int s) {
        const FrameSynthResult& r = raw.at(s);
        return FilterInput{s, &r.bgr, &r.alpha, r.surface.get(), r.backdrop.empty() ? nullptr : &r.backdrop};
      };
      std::vector<FilterInput> window;
      for (int s : TapsOf(t)) {
        if (s != t) window.push_back(input(s));
      }
      FrameSynthResult result = raw.at(t);  // shares the unfiltered images, which are not changed
      result.bgr = FilterAlongSurface(options_.temporal_filter, faces, input(t), window, &result.stats.filtered_pixels,
                                      static_cast<float>(options_.relight_max_gain));
      result.surface.reset();
      result.backdrop.release();
      result.stats.stage_ms["temporal_filter"] += timer.ElapsedMs();
      emit(k, std::move(result));
    });
    // Drop what no later frame's window reaches.
    if (end < order.size()) {
      const int keep_from = frames[order[end]] - 2 * radius;
      raw.erase(raw.begin(), raw.lower_bound(keep_from));
    }
  }
}

}  // namespace vbc
