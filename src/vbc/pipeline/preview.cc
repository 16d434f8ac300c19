#include "vbc/pipeline/preview.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "vbc/raster/rasterizer.h"
#include "vbc/util/exception.h"
#include "vbc/motion/resample.h"
#include "vbc/util/parallel.h"
#include "vbc/util/progress.h"
#include "vbc/util/timer.h"

namespace vbc {

namespace {

const char* kViewNames[] = {"front", "back", "left", "right", "three-quarter"};
const char* kShadingNames[] = {"texture", "parts", "weights"};

// A distinct colour per body part (BGR).
cv::Vec3b PartColor(int part) {
  static const cv::Vec3b colors[kNumBodyParts] = {
      {60, 60, 220},  {80, 140, 240}, {60, 180, 60},  {40, 120, 40},  {220, 120, 40}, {240, 180, 90},
      {250, 230, 160}, {160, 60, 200}, {200, 120, 240}, {230, 190, 250}, {30, 200, 220}, {90, 230, 240},
      {170, 250, 250}, {140, 90, 30},  {190, 150, 80}, {230, 210, 160}};
  return part >= 0 && part < kNumBodyParts ? colors[part] : cv::Vec3b(128, 128, 128);
}

cv::Vec3f SampleBilinear(const cv::Mat& texture, float u, float v) {
  const float x = u * texture.cols - 0.5f;
  const float y = v * texture.rows - 0.5f;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const float fx = x - x0, fy = y - y0;
  auto at = [&](int xx, int yy) {
    xx = std::clamp(xx, 0, texture.cols - 1);
    yy = std::clamp(yy, 0, texture.rows - 1);
    const cv::Vec3b& c = texture.at<cv::Vec3b>(yy, xx);
    return cv::Vec3f(c[0], c[1], c[2]);
  };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

// Checkered floor at y = 0 (0.5 m tiles) fading into a grey backdrop.
void DrawFloor(const Camera& camera, cv::Mat* image, std::vector<float>* floor_depth) {
  const Vec3d center = camera.CenterInWorld();
  const Mat3d world_from_cam = camera.cam_from_world.linear().transpose();
  floor_depth->assign(static_cast<size_t>(image->rows) * image->cols, std::numeric_limits<float>::infinity());
  for (int y = 0; y < image->rows; ++y) {
    for (int x = 0; x < image->cols; ++x) {
      const Vec3d ray_cam((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy, 1.0);
      const Vec3d ray = world_from_cam * ray_cam;
      const float g = 0.62f - 0.18f * static_cast<float>(y) / image->rows;
      cv::Vec3b color(static_cast<uchar>(255 * g), static_cast<uchar>(255 * g), static_cast<uchar>(255 * (g + 0.03f)));
      if (ray.y() < -1e-6 && center.y() > 0) {
        const double t = -center.y() / ray.y();  // ray_cam.z = 1, so t is the camera depth
        const Vec3d p = center + t * ray;
        const int checker = (static_cast<int>(std::floor(p.x() / 0.5)) + static_cast<int>(std::floor(p.z() / 0.5))) & 1;
        const float fade = static_cast<float>(std::exp(-t / 12.0));
        const float base = checker ? 0.78f : 0.55f;
        const float v = fade * base + (1 - fade) * g;
        color = cv::Vec3b(static_cast<uchar>(255 * v), static_cast<uchar>(255 * v), static_cast<uchar>(255 * v));
        (*floor_depth)[static_cast<size_t>(y) * image->cols + x] = static_cast<float>(t);
      }
      image->at<cv::Vec3b>(y, x) = color;
    }
  }
}

Camera TrackingCamera(const PreviewOptions& o, const Vec3d& root, double facing_rad, int w, int h) {
  double angle = facing_rad;
  switch (o.view) {
    case PreviewView::kFront: break;
    case PreviewView::kBack: angle += M_PI; break;
    case PreviewView::kLeft: angle += M_PI / 2; break;
    case PreviewView::kRight: angle -= M_PI / 2; break;
    case PreviewView::kThreeQuarter: angle += M_PI / 4; break;
  }
  // Follow the root vertically too (climbs, jumps), never lower than a crouch.
  const Vec3d target(root.x(), std::max(0.6, root.y() - 0.08), root.z());
  const Vec3d eye = target + Vec3d(o.distance_m * std::sin(angle), 0.25, o.distance_m * std::cos(angle));
  return LookAtCamera("preview", eye, target, Vec3d::UnitY(), o.fov_deg, w, h);
}

}  // namespace

std::string ToString(PreviewView view) { return kViewNames[static_cast<int>(view)]; }

PreviewView PreviewViewFromString(const std::string& name) {
  for (int i = 0; i < 5; ++i) {
    if (name == kViewNames[i]) return static_cast<PreviewView>(i);
  }
  VBC_THROW_INPUT("unknown view '{}' (expected front, back, left, right, three-quarter)", name);
}

std::string ToString(PreviewShading shading) { return kShadingNames[static_cast<int>(shading)]; }

PreviewShading PreviewShadingFromString(const std::string& name) {
  for (int i = 0; i < 3; ++i) {
    if (name == kShadingNames[i]) return static_cast<PreviewShading>(i);
  }
  VBC_THROW_INPUT("unknown shading '{}' (expected texture, parts, weights)", name);
}

void PreviewOptions::Check() const {
  if (cell_width < 32 || cell_height < 32) VBC_THROW_INPUT("preview cell size {}x{} is below 32x32", cell_width, cell_height);
  if (columns < 1) VBC_THROW_INPUT("preview columns = {} must be >= 1", columns);
  if (!(distance_m > 0)) VBC_THROW_INPUT("preview distance = {} must be > 0", distance_m);
  if (!(fov_deg > 1 && fov_deg < 179)) VBC_THROW_INPUT("preview fov = {} must be in (1, 179)", fov_deg);
  if (supersample < 1 || supersample > 4) VBC_THROW_INPUT("preview supersample = {} must be in 1..4", supersample);
}

cv::Mat RenderActorImage(const Actor& actor, const Pose& pose, const Camera& camera,
                         PreviewShading shading, int supersample, bool draw_skeleton) {
  std::vector<Vec3f> positions, normals;
  PoseActorMesh(actor, pose, &positions, &normals);
  RasterOptions raster_options;
  raster_options.supersample = supersample;
  raster_options.compute_barycentrics = true;
  raster_options.compute_labels = true;
  raster_options.compute_coverage = true;
  RasterBuffers buffers;
  Rasterize(raster_options, camera, positions, actor.mesh.faces, actor.face_parts, &buffers);

  cv::Mat image(camera.height, camera.width, CV_8UC3);
  std::vector<float> floor_depth;
  DrawFloor(camera, &image, &floor_depth);

  const Mesh& mesh = actor.mesh;
  const Vec3d light_dir = (camera.cam_from_world.linear().transpose() * Vec3d(-0.3, -0.6, -1.0)).normalized();
  const Vec3f to_light = (-light_dir).cast<float>();
  const Vec3f key = (Vec3f(0.4f, 1.0f, 0.6f)).normalized();
  const std::vector<int> dominant = actor.weights.DominantJoints();
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const int i = buffers.Index(x, y);
      const int f = buffers.face_id[i];
      if (f < 0 || buffers.depth[i] > floor_depth[i]) continue;
      const Vec3i& t = mesh.faces[f];
      const Vec2f& b = buffers.barycentrics[i];
      const float b0 = 1 - b.x() - b.y();
      cv::Vec3f albedo;
      if (shading == PreviewShading::kTexture) {
        const int m = mesh.face_materials.empty() ? 0 : mesh.face_materials[f];
        const Material* material = m < static_cast<int>(mesh.materials.size()) ? &mesh.materials[m] : nullptr;
        if (material && !material->texture.empty()) {
          const Vec2f uv = b0 * mesh.uvs[t[0]] + b.x() * mesh.uvs[t[1]] + b.y() * mesh.uvs[t[2]];
          albedo = SampleBilinear(material->texture, uv.x(), uv.y());
        } else {
          const Vec3f c = material ? material->base_color : Vec3f(0.8f, 0.8f, 0.8f);
          albedo = cv::Vec3f(255 * c.z(), 255 * c.y(), 255 * c.x());
        }
      } else if (shading == PreviewShading::kBodyParts) {
        const cv::Vec3b c = PartColor(actor.face_parts[f]);
        albedo = cv::Vec3f(c[0], c[1], c[2]);
      } else {
        // Colour by dominant joint, hashed.
        const int j = dominant[t[b0 >= b.x() && b0 >= b.y() ? 0 : (b.x() >= b.y() ? 1 : 2)]];
        const uint32_t h = static_cast<uint32_t>(j) * 2654435761u;
        albedo = cv::Vec3f(60 + (h & 0xff) % 190, 60 + ((h >> 8) & 0xff) % 190, 60 + ((h >> 16) & 0xff) % 190);
      }
      Vec3f n = (b0 * normals[t[0]] + b.x() * normals[t[1]] + b.y() * normals[t[2]]).normalized();
      const Vec3f view = (camera.CenterInWorld().cast<float>() - positions[t[0]]).normalized();
      if (n.dot(view) < 0) n = -n;  // back faces seen through holes
      const float shade = 0.38f + 0.45f * std::max(0.f, n.dot(to_light)) + 0.22f * std::max(0.f, n.dot(key));
      const float alpha = buffers.coverage.empty() ? 1.f : buffers.coverage[i] / 255.f;
      cv::Vec3b& out = image.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) {
        const float v = std::min(255.f, albedo[c] * shade);
        out[c] = static_cast<uchar>(alpha * v + (1 - alpha) * out[c]);
      }
    }
  }
  if (draw_skeleton) {
    const std::vector<Rigid3d> world = ForwardKinematics(actor.skeleton, pose);
    for (int j = 1; j < actor.skeleton.num_joints(); ++j) {
      Vec2d a, b;
      if (camera.Project(world[actor.skeleton.parents[j]].translation(), &a) && camera.Project(world[j].translation(), &b)) {
        cv::line(image, cv::Point2d(a.x(), a.y()), cv::Point2d(b.x(), b.y()), cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
        cv::circle(image, cv::Point2d(b.x(), b.y()), 2, cv::Scalar(0, 0, 255), -1, cv::LINE_AA);
      }
    }
  }
  return image;
}

cv::Mat RenderPreviewSheet(const PreviewOptions& options, const Actor& actor, const Motion& motion,
                           PreviewSummary* summary) {
  options.Check();
  Timer timer;
  if (motion.skeleton.joint_names != actor.skeleton.joint_names) {
    throw InputError(motion.source, "", "motion is not on the actor's skeleton (retarget it first)");
  }
  if (motion.frames.empty()) throw InputError(motion.source, "", "motion has no frames");
  FrameRange range;
  if (options.frames.empty()) {
    range.step = std::max(1, motion.num_frames() / 12);
  } else {
    range = ParseFrameRange(options.frames, "--frames");
  }
  const std::vector<int> frames = FrameIndices(range, motion.num_frames(), motion.source);
  const int cells = static_cast<int>(frames.size());
  const int columns = std::min(options.columns, cells);
  const int rows = (cells + columns - 1) / columns;
  cv::Mat sheet(rows * options.cell_height, columns * options.cell_width, CV_8UC3, cv::Scalar(40, 40, 40));

  const int root = 0;
  const int left_hip = actor.canonical_joints[static_cast<int>(CanonicalJoint::kLeftHip)];
  const int right_hip = actor.canonical_joints[static_cast<int>(CanonicalJoint::kRightHip)];
  std::vector<double> min_heights(cells, 0.0);
  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  ProgressBar progress("preview", cells, progress_options);
  ParallelFor(cells, [&](int64_t c) {
    const int frame = frames[c];
    const Pose& pose = motion.frames[frame];
    Camera camera;
    if (options.camera_path) {
      camera = options.camera_path->CameraAt(frame / motion.fps, options.cell_width, options.cell_height);
    } else {
      // Track the root and face the body: facing from the hip axis (right hip -> left hip is +X at rest).
      const std::vector<Rigid3d> world = ForwardKinematics(actor.skeleton, pose);
      const Vec3d across = world[left_hip].translation() - world[right_hip].translation();
      const double facing = std::atan2(-across.z(), across.x());
      camera = TrackingCamera(options, world[root].translation(), facing, options.cell_width, options.cell_height);
    }
    cv::Mat cell = RenderActorImage(actor, pose, camera, options.shading, options.supersample, options.draw_skeleton);
    cv::putText(cell, "frame " + std::to_string(frame), cv::Point(8, 22), cv::FONT_HERSHEY_SIMPLEX, 0.55,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    const int r = static_cast<int>(c) / columns, col = static_cast<int>(c) % columns;
    cell.copyTo(sheet(cv::Rect(col * options.cell_width, r * options.cell_height, options.cell_width, options.cell_height)));
    std::vector<Vec3f> positions;
    SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, pose), &positions, nullptr);
    float lowest = 1e30f;
    for (const Vec3f& p : positions) lowest = std::min(lowest, p.y());
    min_heights[c] = lowest;
    progress.Advance();
  });
  progress.Finish();
  if (summary) {
    summary->cells = cells;
    summary->frames = frames;
    summary->min_vertex_height_m = *std::min_element(min_heights.begin(), min_heights.end());
    summary->ms = timer.ElapsedMs();
  }
  return sheet;
}

}  // namespace vbc
