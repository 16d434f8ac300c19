#include "vbc/tracking/frame_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <unordered_map>

#include <opencv2/imgproc.hpp>

#include "vbc/raster/rasterizer.h"
#include "vbc/tracking/surface_colours.h"
#include "vbc/tracking/visibility.h"
#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"

namespace vbc {

void TrackerOptions::Check() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) VBC_THROW_INPUT("tracker option {} = {} must be > 0", name, v);
  };
  auto non_negative = [](double v, const char* name) {
    if (!(v >= 0) || !std::isfinite(v)) VBC_THROW_INPUT("tracker option {} = {} must be >= 0", name, v);
  };
  non_negative(silhouette_weight, "silhouette_weight");
  non_negative(rim_weight, "rim_weight");
  non_negative(cover_weight, "cover_weight");
  non_negative(keypoint_weight, "keypoint_weight");
  non_negative(marker_weight, "marker_weight");
  non_negative(flow_weight, "flow_weight");
  non_negative(colour_weight, "colour_weight");
  non_negative(limb_search_drop, "limb_search_drop");
  non_negative(limb_search_margin, "limb_search_margin");
  non_negative(recover_margin, "recover_margin");
  non_negative(revise_iou_tie, "revise_iou_tie");
  if (!(revise_colour_gain >= 0 && revise_colour_gain < 1))
    VBC_THROW_INPUT("tracker option revise_colour_gain = {} must be in [0, 1)", revise_colour_gain);
  positive(colour_sigma, "colour_sigma");
  positive(colour_huber, "colour_huber");
  non_negative(colour_blur_px, "colour_blur_px");
  positive(colour_max_change, "colour_max_change");
  if (!(colour_rate > 0 && colour_rate <= 1)) VBC_THROW_INPUT("tracker option colour_rate = {} must be in (0, 1]", colour_rate);
  non_negative(prior_weight, "prior_weight");
  non_negative(pose_prior_weight, "pose_prior_weight");
  non_negative(collision_weight, "collision_weight");
  positive(huber_px, "huber_px");
  positive(keypoint_sigma_px, "keypoint_sigma_px");
  positive(marker_sigma_m, "marker_sigma_m");
  positive(prior_translation_sigma_m, "prior_translation_sigma_m");
  positive(prior_rotation_sigma_rad, "prior_rotation_sigma_rad");
  positive(sample_spacing_m, "sample_spacing_m");
  positive(max_match_distance_px, "max_match_distance_px");
  if (!(min_keypoint_confidence >= 0 && min_keypoint_confidence <= 1))
    VBC_THROW_INPUT("tracker option min_keypoint_confidence = {} must be in [0, 1]", min_keypoint_confidence);
  if (contour_stride_px < 1) VBC_THROW_INPUT("tracker option contour_stride_px = {} must be >= 1", contour_stride_px);
  if (max_rim_per_camera < 8) VBC_THROW_INPUT("tracker option max_rim_per_camera = {} must be >= 8", max_rim_per_camera);
  if (outer_iterations < 1) VBC_THROW_INPUT("tracker option outer_iterations = {} must be >= 1", outer_iterations);
  if (solver_iterations < 1) VBC_THROW_INPUT("tracker option solver_iterations = {} must be >= 1", solver_iterations);
  if (flow_points_per_camera < 0) VBC_THROW_INPUT("tracker option flow_points_per_camera = {} must be >= 0", flow_points_per_camera);
  if (!(limb_search_iou >= 0 && limb_search_iou <= 1)) VBC_THROW_INPUT("tracker option limb_search_iou = {} must be in [0, 1]", limb_search_iou);
  if (limb_refine_candidates < 0) VBC_THROW_INPUT("tracker option limb_refine_candidates = {} must be >= 0", limb_refine_candidates);
  if (!(recover_iou >= 0 && recover_iou <= 1)) VBC_THROW_INPUT("tracker option recover_iou = {} must be in [0, 1]", recover_iou);
  if (min_markers < 1) VBC_THROW_INPUT("tracker option min_markers = {} must be >= 1", min_markers);
  if (!(image_scale >= 0 && image_scale <= 1)) VBC_THROW_INPUT("tracker option image_scale = {} must be in [0, 1] (0 = auto)", image_scale);
  if (search_orientations < 1) VBC_THROW_INPUT("tracker option search_orientations = {} must be >= 1", search_orientations);
  if (min_cameras < 1) VBC_THROW_INPUT("tracker option min_cameras = {} must be >= 1", min_cameras);
}

int FrameObservation::CamerasWithMasks() const {
  return static_cast<int>(std::count_if(masks.begin(), masks.end(), [](const MaskField& m) { return !m.empty(); }));
}

int FrameObservation::CamerasSeeing() const {
  std::vector<bool> sees(masks.size(), false);
  for (size_t c = 0; c < masks.size(); ++c) sees[c] = !masks[c].empty();
  for (const PointTarget& k : keypoints) {
    if (k.camera >= 0 && k.camera < static_cast<int>(sees.size())) sees[k.camera] = true;
  }
  return static_cast<int>(std::count(sees.begin(), sees.end(), true));
}

namespace {
// How far a joint of each limit row turns from the rest pose before the pose prior resists (rad):
// joints the silhouettes hardly see (spine and neck chains, wrists, toes) are stiff.
double RestPriorSigma(const std::string& row) {
  if (row == "free") return 1e9;
  if (row == "spine") return 0.25;
  if (row == "neck") return 0.3;
  if (row == "clavicle") return 0.8;
  if (row == "wrist" || row == "finger") return 0.6;
  if (row == "ankle") return 0.8;
  if (row == "toe") return 0.4;
  return 1.5;  // shoulder, elbow, hip, knee
}
}  // namespace

std::vector<int> SampleSurfaceVertices(const Mesh& mesh, double spacing_m) {
  VBC_CHECK(spacing_m > 0);
  struct Cell {
    int vertex = -1;
    double distance = std::numeric_limits<double>::infinity();
  };
  std::unordered_map<int64_t, Cell> cells;
  auto key = [](int64_t x, int64_t y, int64_t z) { return (x + 4096) * 67108864 + (y + 4096) * 8192 + (z + 4096); };
  std::vector<bool> seen_weld(mesh.num_welded(), false);
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (!mesh.weld.empty()) {
      if (seen_weld[mesh.weld[v]]) continue;  // one of the copies a UV seam makes
      seen_weld[mesh.weld[v]] = true;
    }
    const Vec3d p = mesh.positions[v].cast<double>() / spacing_m;
    const Vec3d cell = p.array().floor();
    const double d = (p - cell - Vec3d::Constant(0.5)).norm();
    Cell& c = cells[key(static_cast<int64_t>(cell.x()), static_cast<int64_t>(cell.y()), static_cast<int64_t>(cell.z()))];
    if (d < c.distance) c = {v, d};
  }
  std::vector<int> vertices;
  vertices.reserve(cells.size());
  for (const auto& [k, c] : cells) vertices.push_back(c.vertex);
  std::sort(vertices.begin(), vertices.end());
  return vertices;
}

FrameTracker::FrameTracker(const TrackerOptions& options, const Actor& actor,
                           const std::vector<Camera>& cameras)
    : options_(options),
      actor_(&actor),
      cameras_(&cameras),
      param_(MakePoseParameterization(actor)),
      model_(actor, param_),
      base_(RestPose(actor.skeleton)) {
  options_.Check();
  samples_ = SampleSurfaceVertices(actor.mesh, options_.sample_spacing_m);
  // The trunk capsule: pelvis to neck, as thick as the trunk's thinnest tenth at rest.
  trunk_from_ = actor.canonical_joints[static_cast<int>(CanonicalJoint::kPelvis)];
  trunk_to_ = actor.canonical_joints[static_cast<int>(CanonicalJoint::kNeck)];
  const std::vector<Rigid3d> rest = RestWorldFromJoint(actor.skeleton);
  const Vec3d a = rest[trunk_from_].translation(), b = rest[trunk_to_].translation();
  std::vector<double> distances;
  for (int v : samples_) {
    const auto part = static_cast<BodyPart>(actor.vertex_parts.empty() ? 255 : actor.vertex_parts[v]);
    const Vec3d p = actor.mesh.positions[v].cast<double>();
    if (part == BodyPart::kChest || part == BodyPart::kAbdomen) {
      const double t = std::clamp((p - a).dot(b - a) / std::max(1e-12, (b - a).squaredNorm()), 0.0, 1.0);
      if (t > 0.05 && t < 0.95) distances.push_back((p - (a + t * (b - a))).norm());
    }
    if (part == BodyPart::kLeftForearm || part == BodyPart::kRightForearm || part == BodyPart::kLeftHand || part == BodyPart::kRightHand)
      arm_samples_.push_back(v);
  }
  if (!distances.empty()) {
    std::nth_element(distances.begin(), distances.begin() + distances.size() / 10, distances.end());
    trunk_radius_m_ = 0.8 * distances[distances.size() / 10];
  }
}

std::vector<double> FrameTracker::SilhouetteIou(const FrameObservation& observation,
                                                const Pose& pose, double* mean) const {
  std::vector<Vec3f> positions;
  SkinMesh(actor_->mesh.positions, {}, actor_->weights, SkinningTransforms(actor_->skeleton, pose), &positions, nullptr);
  const int num_cameras = static_cast<int>(cameras_->size());
  std::vector<double> iou(num_cameras, -1);
  ParallelFor(num_cameras, [&](int64_t c) {
    const MaskField& field = observation.masks[c];
    if (field.empty()) return;
    const RasterBuffers buffers = RasterizeDepth((*cameras_)[c], positions, actor_->mesh.faces);
    int both = 0, model_area = 0;
    for (int y = 0; y < buffers.height; ++y) {
      const float* outside = field.outside.ptr<float>(y);
      for (int x = 0; x < buffers.width; ++x) {
        if (buffers.face_id[buffers.Index(x, y)] < 0) continue;
        ++model_area;
        both += outside[x] == 0;
      }
    }
    const int either = model_area + field.area - both;
    iou[c] = either > 0 ? static_cast<double>(both) / either : 0;
  });
  double sum = 0;
  int used = 0;
  for (double v : iou) {
    if (v >= 0) sum += v, ++used;
  }
  if (mean != nullptr) *mean = used > 0 ? sum / used : 0;
  return iou;
}

void FrameTracker::FindCorrespondences(const FrameObservation& observation, const Pose& pose,
                                       std::vector<RimVertex>* rim,
                                       std::vector<OutlineMatch>* matches,
                                       const SurfaceColours* colours,
                                       std::vector<ColourSample>* visible) const {
  std::vector<Vec3f> positions;
  SkinMesh(actor_->mesh.positions, {}, actor_->weights, SkinningTransforms(actor_->skeleton, pose), &positions, nullptr);
  const int num_cameras = static_cast<int>(cameras_->size());
  std::vector<std::vector<RimVertex>> rim_per(num_cameras);
  std::vector<std::vector<OutlineMatch>> matches_per(num_cameras);
  std::vector<std::vector<ColourSample>> visible_per(num_cameras);
  ParallelFor(num_cameras, [&](int64_t c) {
    const MaskField& field = observation.masks[c];
    if (field.empty()) return;
    const Camera& camera = (*cameras_)[c];
    const RasterBuffers buffers = RasterizeDepth(camera, positions, actor_->mesh.faces);
    if (colours != nullptr && visible != nullptr && c < static_cast<int64_t>(observation.colour.size()) && !observation.colour[c].empty())
      visible_per[c] = VisibleColourSamples(static_cast<int>(c), positions, buffers, *colours);
    cv::Mat silhouette(buffers.height, buffers.width, CV_8UC1);
    for (int i = 0; i < buffers.width * buffers.height; ++i) silhouette.data[i] = buffers.face_id[i] >= 0 ? 255 : 0;
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(silhouette, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    size_t total = 0;
    for (const auto& contour : contours) total += contour.size();
    if (total == 0) return;
    const size_t stride = std::max<size_t>(1, (total + options_.max_rim_per_camera - 1) / options_.max_rim_per_camera);
    // Rim pixels -> the vertex of their face nearest to them.
    std::vector<bool> taken(actor_->mesh.num_vertices(), false);
    std::vector<Vec2d> rim_pixels;
    for (const auto& contour : contours) {
      for (size_t i = 0; i < contour.size(); i += stride) {
        const int face = buffers.face_id[buffers.Index(contour[i].x, contour[i].y)];
        if (face < 0) continue;
        int best = -1;
        double best_d = std::numeric_limits<double>::infinity();
        Vec2d best_pixel = Vec2d::Zero();
        for (int k = 0; k < 3; ++k) {
          const int v = actor_->mesh.faces[face][k];
          Vec2d pixel;
          if (!camera.Project(positions[v].cast<double>(), &pixel)) continue;
          const double d = (pixel - Vec2d(contour[i].x, contour[i].y)).squaredNorm();
          if (d < best_d) best_d = d, best = v, best_pixel = pixel;
        }
        if (best < 0 || taken[best]) continue;
        taken[best] = true;
        rim_per[c].push_back({static_cast<int>(c), best});
        rim_pixels.push_back(best_pixel);
      }
    }
    // Mask outline samples -> the nearest rim vertex.
    const double max_d2 = options_.max_match_distance_px * options_.max_match_distance_px;
    for (const Vec2d& m : field.contour) {
      int best = -1;
      double best_d = max_d2;
      for (size_t r = 0; r < rim_pixels.size(); ++r) {
        const double d = (rim_pixels[r] - m).squaredNorm();
        if (d < best_d) best_d = d, best = static_cast<int>(r);
      }
      if (best >= 0) matches_per[c].push_back({static_cast<int>(c), rim_per[c][best].vertex, m});
    }
  });
  rim->clear();
  matches->clear();
  if (visible != nullptr) visible->clear();
  for (int c = 0; c < num_cameras; ++c) {
    rim->insert(rim->end(), rim_per[c].begin(), rim_per[c].end());
    matches->insert(matches->end(), matches_per[c].begin(), matches_per[c].end());
    if (visible != nullptr) visible->insert(visible->end(), visible_per[c].begin(), visible_per[c].end());
  }
}

std::vector<ColourSample> FrameTracker::VisibleColourSamples(int camera_index, const std::vector<Vec3f>& positions,
                                                             const RasterBuffers& buffers,
                                                             const SurfaceColours& colours) const {
  const Camera& camera = (*cameras_)[camera_index];
  std::vector<ColourSample> visible;
  for (size_t i = 0; i < samples_.size() && i < colours.known.size(); ++i) {
    if (!colours.known[i]) continue;
    const int v = samples_[i];
    Vec2d pixel;
    int x = 0, y = 0;
    if (!VisibleInBuffers(camera, buffers, positions[v], &pixel, &x, &y)) continue;
    visible.push_back({camera_index, v, colours.colour[i]});
  }
  return visible;
}

std::vector<std::unique_ptr<ModelTerm>> FrameTracker::FixedTerms(const TermContext& context,
                                                                  const FrameObservation& observation,
                                                                  const std::vector<const MaskField*>& fields,
                                                                  const std::vector<double>* prediction,
                                                                  const std::vector<PointTarget>& flow) const {
  const int np = param_.num_parameters();
  std::vector<std::unique_ptr<ModelTerm>> terms;
  if (options_.silhouette_weight > 0)
    terms.push_back(std::make_unique<SilhouetteTerm>(context, fields, samples_, options_.silhouette_weight, options_.huber_px));
  std::vector<PointTarget> keypoints;
  for (const PointTarget& k : observation.keypoints) {
    if (k.weight >= options_.min_keypoint_confidence) keypoints.push_back(k);
  }
  if (!keypoints.empty() && options_.keypoint_weight > 0)
    terms.push_back(std::make_unique<PointTerm>(context, keypoints, options_.keypoint_weight, options_.keypoint_sigma_px, 3 * options_.keypoint_sigma_px, "keypoints"));
  if (!observation.markers.empty() && options_.marker_weight > 0)
    terms.push_back(std::make_unique<MarkerTerm>(context, observation.markers, options_.marker_weight, options_.marker_sigma_m, 3 * options_.marker_sigma_m));
  if (!flow.empty() && options_.flow_weight > 0)
    terms.push_back(std::make_unique<PointTerm>(context, flow, options_.flow_weight, 1.0, options_.huber_px, "flow"));
  if (options_.collision_weight > 0 && !arm_samples_.empty() && trunk_radius_m_ > 0)
    terms.push_back(std::make_unique<CollisionTerm>(context, arm_samples_, trunk_from_, trunk_to_, trunk_radius_m_, options_.collision_weight));
  if (options_.pose_prior_weight > 0) {
    std::vector<double> sigma(np, 1e9);
    for (size_t k = 0; k < param_.free_joints.size(); ++k) {
      const double s = RestPriorSigma(param_.limit_names[k]);
      for (int i = 0; i < 3; ++i) sigma[PoseParameterization::RotationOffset(static_cast<int>(k)) + i] = s;
    }
    terms.push_back(std::make_unique<PriorTerm>(context, std::vector<double>(np, 0.0), sigma, options_.pose_prior_weight / np, "pose_prior"));
  }
  if (prediction != nullptr && options_.prior_weight > 0) {
    std::vector<double> sigma(np, options_.prior_rotation_sigma_rad);
    for (int i = 0; i < 3; ++i) sigma[i] = options_.prior_translation_sigma_m;
    terms.push_back(std::make_unique<PriorTerm>(context, *prediction, sigma, options_.prior_weight / np));
  }
  return terms;
}

std::vector<int> FrameTracker::ConstantCoordinates(FitStage stage) const {
  std::vector<int> constant;
  if (stage == FitStage::kAll) return constant;
  for (size_t k = 0; k < param_.free_joints.size(); ++k) {
    const std::string& row = param_.limit_names[k];
    const bool moves = row == "free" || (stage == FitStage::kTrunk && (row == "spine" || row == "neck" || row == "clavicle" || row == "shoulder" || row == "hip"));
    if (moves) continue;
    for (int i = 0; i < 3; ++i) constant.push_back(PoseParameterization::RotationOffset(static_cast<int>(k)) + i);
  }
  return constant;
}

bool FrameTracker::Solve(const std::vector<ModelTerm*>& terms, const std::vector<int>& constant,
                         std::vector<double>* x, ceres::Solver::Summary* summary) const {
  const int np = param_.num_parameters();
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (ModelTerm* term : terms) {
    if (term->num_residuals() > 0) problem.AddResidualBlock(term, nullptr, x->data());
  }
  if (problem.NumResidualBlocks() == 0) return false;
  if (!constant.empty()) problem.SetManifold(x->data(), new ceres::SubsetManifold(np, constant));
  for (size_t k = 0; k < param_.free_joints.size(); ++k) {
    const int offset = PoseParameterization::RotationOffset(static_cast<int>(k));
    for (int i = 0; i < 3; ++i) {
      if (param_.limits[k].lower[i] > -9) problem.SetParameterLowerBound(x->data(), offset + i, param_.limits[k].lower[i]);
      if (param_.limits[k].upper[i] < 9) problem.SetParameterUpperBound(x->data(), offset + i, param_.limits[k].upper[i]);
    }
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options_.solver_iterations;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.num_threads = 1;  // the terms parallelize themselves
  solver_options.function_tolerance = 1e-5;
  solver_options.parameter_tolerance = 1e-6;
  ceres::Solve(solver_options, &problem, summary);
  return true;
}

namespace {
// 0.5 x the sum of a term's squared residuals at `x`.
double CostOf(const ModelTerm& term, const std::vector<double>& x) {
  std::vector<double> r(term.num_residuals());
  const double* params[] = {x.data()};
  term.Evaluate(params, r.data(), nullptr);
  double c = 0;
  for (double v : r) c += 0.5 * v * v;
  return c;
}
}  // namespace

FrameFit FrameTracker::Fit(const FrameObservation& observation, std::vector<double> x0,
                           const std::vector<double>* prediction,
                           const std::vector<PointTarget>& flow, int outer_iterations,
                           FitStage stage, const SurfaceColours* colours) const {
  const int np = param_.num_parameters();
  VBC_CHECK_EQ(static_cast<int>(x0.size()), np);
  VBC_CHECK_EQ(observation.masks.size(), cameras_->size());
  ClampToLimits(param_, &x0);
  if (outer_iterations <= 0) outer_iterations = options_.outer_iterations;
  const TermContext context{&model_, &base_, cameras_};
  std::vector<const MaskField*> fields;
  for (const MaskField& m : observation.masks) fields.push_back(m.empty() ? nullptr : &m);
  std::vector<const cv::Mat*> images(cameras_->size(), nullptr);
  for (size_t c = 0; c < images.size() && c < observation.colour.size(); ++c) images[c] = &observation.colour[c];
  const bool use_colour = colours != nullptr && !colours->empty() && options_.colour_weight > 0;

  // Terms that keep their correspondences for the whole time step; coordinates a coarse stage keeps.
  const std::vector<std::unique_ptr<ModelTerm>> fixed_terms = FixedTerms(context, observation, fields, prediction, flow);
  const std::vector<int> constant = ConstantCoordinates(stage);

  FrameFit fit;
  std::vector<double> x = x0;
  std::unique_ptr<ContourTerm> contour;
  std::unique_ptr<ColourTerm> colour;
  for (int outer = 0; outer < outer_iterations; ++outer) {
    // Correspondences at the current pose: outlines both ways, the vertices each camera sees.
    std::vector<RimVertex> rim;
    std::vector<OutlineMatch> matches;
    std::vector<ColourSample> visible;
    FindCorrespondences(observation, PoseFromParameters(param_, x.data(), base_), &rim, &matches,
                        use_colour ? colours : nullptr, &visible);
    contour.reset();
    if (!rim.empty() && (options_.rim_weight > 0 || options_.cover_weight > 0))
      contour = std::make_unique<ContourTerm>(context, fields, std::move(rim), std::move(matches), options_.rim_weight, options_.cover_weight, options_.huber_px);
    colour.reset();
    if (!visible.empty())
      colour = std::make_unique<ColourTerm>(context, images, std::move(visible), options_.colour_weight, options_.colour_sigma, options_.colour_huber);

    std::vector<ModelTerm*> terms;
    for (const auto& term : fixed_terms) terms.push_back(term.get());
    if (contour) terms.push_back(contour.get());
    if (colour) terms.push_back(colour.get());
    const std::vector<double> before = x;
    ceres::Solver::Summary summary;
    if (!Solve(terms, constant, &x, &summary)) break;
    fit.iterations += static_cast<int>(summary.iterations.size()) - 1;
    fit.energy = summary.final_cost;
    // Converged: the correspondences would not change.
    double change = 0;
    for (int i = 0; i < np; ++i) change = std::max(change, std::abs(x[i] - before[i]));
    if (change < 1e-4) break;
  }

  for (const auto& term : fixed_terms) fit.term_costs[term->name()] += CostOf(*term, x);
  if (contour) fit.term_costs[contour->name()] += CostOf(*contour, x);
  if (colour) fit.term_costs[colour->name()] += CostOf(*colour, x);
  fit.x = x;
  fit.pose = PoseFromParameters(param_, x.data(), base_);
  fit.iou = SilhouetteIou(observation, fit.pose, &fit.mean_iou);
  if (observation.CamerasWithMasks() == 0) {
    const double keypoints = KeypointAgreement(observation, fit.pose);
    fit.mean_iou = std::max(0.0, keypoints >= 0 ? keypoints : MarkerAgreement(observation, fit.pose));
  }
  return fit;
}

double FrameTracker::KeypointAgreement(const FrameObservation& observation, const Pose& pose) const {
  const std::vector<Rigid3d> world = ForwardKinematics(actor_->skeleton, pose);
  const double sigma = options_.keypoint_sigma_px;
  double sum = 0, weight = 0;
  for (const PointTarget& k : observation.keypoints) {
    if (!k.is_joint || k.weight < options_.min_keypoint_confidence) continue;
    if (k.camera < 0 || k.camera >= static_cast<int>(cameras_->size())) continue;
    Vec2d pixel;
    const bool in_front = (*cameras_)[k.camera].Project(world[k.index].translation(), &pixel);
    const double d2 = in_front ? (pixel - k.pixel).squaredNorm() : std::numeric_limits<double>::infinity();
    sum += k.weight * std::exp(-d2 / (2 * sigma * sigma));
    weight += k.weight;
  }
  return weight > 0 ? sum / weight : -1;
}

double FrameTracker::MarkerAgreement(const FrameObservation& observation, const Pose& pose) const {
  const std::vector<Rigid3d> world = ForwardKinematics(actor_->skeleton, pose);
  const double sigma = options_.marker_sigma_m;
  double sum = 0, weight = 0;
  for (const MarkerTarget& m : observation.markers) {
    if (m.joint < 0 || m.joint >= static_cast<int>(world.size())) continue;
    const double d2 = (world[m.joint].translation() - m.position).squaredNorm();
    sum += m.weight * std::exp(-d2 / (2 * sigma * sigma));
    weight += m.weight;
  }
  return weight > 0 ? sum / weight : -1;
}

bool FrameTracker::Observes(const FrameObservation& observation) const {
  return observation.CamerasSeeing() >= options_.min_cameras ||
         static_cast<int>(observation.markers.size()) >= options_.min_markers;
}

}  // namespace vbc
