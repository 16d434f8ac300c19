#include "vbc/synthesis/database_lighting.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "vbc/synthesis/relighting.h"
#include "vbc/util/logging.h"
#include "vbc/util/parallel.h"
#include "vbc/util/timer.h"

namespace vbc::synthesis {

namespace {

constexpr int kLightingVertexStep = 4;  // every 4th vertex is sampled
constexpr int kLightingCacheVersion = 3;  // 3: per-part lighting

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
    const int n = std::min<int>(o.relight.lighting_frames, static_cast<int>(done.size()));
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
    const cv::Mat mask = ErodedSourceMask(database.ReadMask(im.sequence, im.frame, im.camera), o.sources.mask_erode_px);
    const cv::Mat ghost = DiscontinuityMask(view, connected, o.sources.depth_edge_m, std::max(1, DeghostRadius(o.sources.deghost_px, view.width)));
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
  return {{"version", kLightingCacheVersion}, {"frames_per_sequence", o.relight.lighting_frames},
          {"vertex_step", kLightingVertexStep}, {"frame_views", database.TotalFrameViewCount()},
          {"sequences", database.Sequences().size()}, {"actor_vertices", actor.mesh.num_vertices()},
          {"mask_erode_px", o.sources.mask_erode_px}, {"deghost_px", o.sources.deghost_px}, {"depth_edge_m", o.sources.depth_edge_m},
          {"per_part", o.relight.per_part},
          {"to_light", {o.scene.light_dir.x(), o.scene.light_dir.y(), o.scene.light_dir.z()}}};
}

}  // namespace

LightingModel DatabaseLighting(const Database& database, const Actor& actor, const ConnectedParts& connected,
                               const SynthOptions& o, const std::vector<uint8_t>& closed_faces,
                               const ShadowCaster& caster, Json* summary) {
  // DB/lighting.json (written by --cache-lighting, or by vbc before issue 26), then the cache file,
  // whose key also names the database (one plan folder may serve several databases).
  namespace fs = std::filesystem;
  const fs::path in_database = database.folder() / "lighting.json";
  const Json key = LightingCacheKey(database, actor, o);
  const bool cache_in_database =
      !o.relight.cache_file.empty() && fs::weakly_canonical(o.relight.cache_file) == fs::weakly_canonical(in_database);
  Json cache_key = key;
  if (!cache_in_database) cache_key["database"] = fs::absolute(database.folder()).lexically_normal().string();
  std::vector<std::pair<fs::path, Json>> caches = {{in_database, key}};
  if (!o.relight.cache_file.empty() && !cache_in_database) caches.emplace_back(o.relight.cache_file, cache_key);
  for (const auto& [path, wanted] : caches) {
    std::error_code ec;
    if (!fs::exists(path, ec)) continue;
    try {
      Json cached = ReadJsonFile(path);
      if (cached.value("key", Json()) == wanted) {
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
  const Vec3f to_light = o.scene.light_dir.normalized().cast<float>();
  const std::vector<LightingSample> samples =
      CollectLightingSamples(database, actor, connected, o, closed_faces, caster, to_light);
  LightingFitOptions fit_options;
  fit_options.per_part = o.relight.per_part;
  const LightingFit fit = FitLighting(samples, actor.mesh.num_vertices(), database.NumCameras(), fit_options, to_light);
  VBC_LOG_INFO("lighting fitted on {} samples of {} vertices in {:.1f} s: relative residual {:.3f} flat, {:.3f} fitted{}",
               fit.samples, fit.vertices, timer.ElapsedMs() / 1000, fit.median_flat, fit.median_fitted,
               fit.model.valid() ? "" : " (too few samples: no relighting)");
  Json cache = fit.ToJson();
  cache["key"] = cache_key;
  *summary = cache;
  (*summary)["source"] = "fitted";
  (*summary)["fit_ms"] = timer.ElapsedMs();
  if (o.relight.cache_file.empty()) return fit.model;
  try {
    WriteJsonFile(o.relight.cache_file, cache);
    (*summary)["file"] = o.relight.cache_file.string();
  } catch (const std::exception& e) {
    VBC_LOG_WARN("could not cache the lighting in {}: {}", o.relight.cache_file.string(), e.what());
  }
  return fit.model;
}

}  // namespace vbc::synthesis
