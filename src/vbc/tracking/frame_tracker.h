// One multi-view time step: the pose whose skinned mesh best explains the cameras' masks (and
// keypoints, markers, optical flow), by Levenberg-Marquardt in Ceres with joint limits as bounds
// (paper §4). Correspondences along the outlines are found again at each outer iteration (ICP).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/body/actor.h"
#include "vbc/camera/camera.h"
#include "vbc/tracking/articulated_model.h"
#include "vbc/tracking/energy_terms.h"
#include "vbc/tracking/mask_field.h"
#include "vbc/tracking/pose_parameters.h"

namespace vbc {

struct TrackerOptions {
  // Energy weights (relative; each term's share = weight x its mean squared residual).
  double silhouette_weight = 3.0;  // sampled vertices onto the masks
  double rim_weight = 1.0;         // model rim onto the mask outline
  double cover_weight = 1.0;       // mask outline onto the model rim
  double keypoint_weight = 0.5;    // joints onto 2D keypoints (when given)
  double marker_weight = 1.0;      // joints onto 3D markers (when given)
  double flow_weight = 0.3;        // surface points onto their optical flow (appearance)
  double colour_weight = 1.0;      // visible surface points onto their reference colour (appearance)
  double prior_weight = 0.3;       // constant-velocity prior
  double collision_weight = 1.0;   // hands and forearms kept out of the trunk
  double pose_prior_weight = 0.3;  // joint rotations toward the rest pose, per joint's stiffness
                                   // (spine and neck chains, wrists and toes stiff, limbs loose)
  double huber_px = 3;             // robust cost's threshold for pixel residuals, > 0
  double colour_sigma = 0.05;      // colour difference (of 1 = white) one unit of the colour term
  double colour_huber = 2;         // robust cost's threshold for colour residuals, in colour_sigma
  double colour_blur_px = 2;       // Gaussian blur of the images the colour term samples, px
  double colour_rate = 0.2;        // how fast the reference colours follow the fitted frames, (0, 1]
  double colour_max_change = 0.15; // a vertex whose colour changes more is not followed (a misfit)
  double keypoint_sigma_px = 6;    // keypoint uncertainty at confidence 1, px
  double min_keypoint_confidence = 0.3;  // keypoints below are ignored, [0, 1]
  double marker_sigma_m = 0.03;    // marker-to-joint uncertainty (markers are not joint centres), m
  double prior_translation_sigma_m = 0.02;  // per-frame deviation from constant velocity, m
  double prior_rotation_sigma_rad = 0.15;   // the same for joint rotations, rad
  double sample_spacing_m = 0.045;  // spacing of the vertices the silhouette term samples, m
  int contour_stride_px = 4;        // outline samples every N pixels, >= 1
  int max_rim_per_camera = 250;     // rim vertices per camera, >= 8
  double max_match_distance_px = 80;  // outline samples farther from the model rim are ignored
  int outer_iterations = 4;         // correspondence updates per time step, >= 1
  int solver_iterations = 12;       // Levenberg-Marquardt iterations per outer iteration, >= 1
  int flow_points_per_camera = 120; // surface points followed by optical flow per camera (0 = off)
  double limb_search_iou = 0.9;     // below this mean silhouette IoU (or limb_search_margin
                                    // below the best running median of the sequence yet, when that
                                    // is lower; or limb_search_drop below the running median) the
                                    // limbs are searched again (a limb the fit left hidden in the
                                    // body's silhouette); [0, 1]
  double limb_search_margin = 0.06; // see limb_search_iou, >= 0
  double limb_search_drop = 0.015;  // see limb_search_iou, >= 0
  int limb_refine_candidates = 1;   // per elbow bend, an arm's best candidates of the limb search fitted briefly
                                    // each, the best fit kept (0 = the best candidate by IoU)
  double recover_iou = 0.75;        // a time step with a lower mean silhouette IoU (or lower than
                                    // recover_margin below the sequence's best running median yet,
                                    // when that is lower) is re-initialized
  double recover_margin = 0.2;      // see recover_iou, >= 0
  bool backward_pass = true;        // fit the sequence again from its end, keep the better fits
  double revise_iou_tie = 0.003;    // the backward pass's refit within this mean silhouette IoU
                                    // below the kept fit is a tie, broken by the colours: the fit
                                    // whose surface colours differ less from the sequence's
                                    // appearance model (by revise_colour_gain) is kept; >= 0
  double revise_colour_gain = 0.05; // see revise_iou_tie: the relative drop of the mean colour
                                    // difference that breaks a tie, [0, 1)
  int search_orientations = 8;      // root orientations tried by the global search, >= 1
  int min_cameras = 2;              // cameras that must see the actor for a time step to be tracked
  int min_markers = 4;              // ... or 3D markers it must have (tracked from them alone), >= 1
  // Images, masks and keypoints are read at this scale of the cameras' size (the cameras scaled
  // with them), [0, 1]: large footage (1080p and up) tracks at a fraction of the cost. Pixel
  // options (huber_px, colour_blur_px, ...) are in the scaled images' pixels. 0 = auto: the
  // largest image side at most kAutoImageSide pixels (a studio's 640x480 at full size, 1080p at
  // about half).
  double image_scale = 0;
  static constexpr int kAutoImageSide = 1024;

  // Throws InputError naming the field, the value and the rule.
  void Check() const;
};

// What one time step gives the tracker (all per camera, in the calibration's order).
struct FrameObservation {
  std::vector<MaskField> masks;       // empty field: the camera sees nothing (left out)
  std::vector<cv::Mat> gray;          // CV_8UC1 images for optical flow (may be empty)
  std::vector<cv::Mat> colour;        // CV_32FC3 images for the colour term (ColourImage; may be empty)
  std::vector<PointTarget> keypoints; // joints (skeleton indices) onto pixels, weight = confidence
  std::vector<MarkerTarget> markers;  // joints onto 3D positions
  int CamerasSeeing() const;      // cameras with a mask or keypoints
  int CamerasWithMasks() const;
};

struct FrameFit {
  std::vector<double> x;   // parameters
  Pose pose;
  double energy = 0;       // final cost (0.5 x sum of squared residuals)
  std::vector<double> iou;  // per camera: the model's silhouette over the mask (-1 = left out)
  double mean_iou = 0;     // over the cameras used; without any mask, KeypointAgreement instead
                           // (without keypoints either, MarkerAgreement)
  int iterations = 0;      // Levenberg-Marquardt iterations, all outer iterations
  std::map<std::string, double> term_costs;  // final cost per term
};

struct SurfaceColours;
struct RasterBuffers;

// Which joints a fit moves: coarse to fine, as a search from far away needs (the body's place and
// orientation first, then the trunk and the limbs' roots, then everything).
enum class FitStage { kRoot, kTrunk, kAll };

class FrameTracker {
 public:
  FrameTracker(const TrackerOptions& options, const Actor& actor,
               const std::vector<Camera>& cameras);

  const TrackerOptions& options() const { return options_; }
  const Actor& actor() const { return *actor_; }
  const std::vector<Camera>& cameras() const { return *cameras_; }
  const PoseParameterization& parameterization() const { return param_; }
  const ArticulatedModel& model() const { return model_; }
  const std::vector<int>& sample_vertices() const { return samples_; }
  const Pose& base() const { return base_; }

  // Fits from `x0`; `prediction` (may be null) feeds the temporal prior; `flow` are the
  // optical-flow targets (vertices); `colours` (may be null) the colour term's reference.
  // `outer_iterations` 0 = the options'.
  FrameFit Fit(const FrameObservation& observation, std::vector<double> x0,
               const std::vector<double>* prediction, const std::vector<PointTarget>& flow,
               int outer_iterations = 0, FitStage stage = FitStage::kAll,
               const SurfaceColours* colours = nullptr) const;

  // Silhouette IoU of `pose` per camera (-1 where the camera is left out) and their mean.
  std::vector<double> SilhouetteIou(const FrameObservation& observation, const Pose& pose,
                                    double* mean) const;

  // How well `pose`'s joints project onto the keypoints: the confidence-weighted mean of
  // exp(-d^2 / (2 sigma^2)) over the keypoints of at least min_keypoint_confidence (d = pixel
  // distance, sigma = keypoint_sigma_px), in [0, 1]; -1 without such keypoints.
  double KeypointAgreement(const FrameObservation& observation, const Pose& pose) const;
  // The same for 3D markers: the weighted mean of exp(-d^2 / (2 sigma^2)), d the joint's distance
  // to its marker, sigma = marker_sigma_m; -1 without markers.
  double MarkerAgreement(const FrameObservation& observation, const Pose& pose) const;
  // Whether the time step can be tracked: min_cameras cameras see the actor (masks or keypoints),
  // or it has min_markers markers.
  bool Observes(const FrameObservation& observation) const;

  // The known sample vertices camera `camera_index` sees (depth test against `buffers`).
  std::vector<ColourSample> VisibleColourSamples(int camera_index, const std::vector<Vec3f>& positions,
                                                 const RasterBuffers& buffers,
                                                 const SurfaceColours& colours) const;

 private:
  // The terms whose correspondences hold for a whole time step (silhouette, keypoints, markers,
  // flow, collision, the priors).
  std::vector<std::unique_ptr<ModelTerm>> FixedTerms(const TermContext& context, const FrameObservation& observation,
                                                     const std::vector<const MaskField*>& fields,
                                                     const std::vector<double>* prediction,
                                                     const std::vector<PointTarget>& flow) const;
  // The rotation coordinates `stage` keeps constant.
  std::vector<int> ConstantCoordinates(FitStage stage) const;
  // Levenberg-Marquardt on `terms` from `*x` within the joint limits; false without residuals.
  bool Solve(const std::vector<ModelTerm*>& terms, const std::vector<int>& constant,
             std::vector<double>* x, ceres::Solver::Summary* summary) const;

  // Rim vertices per camera and outline matches at the current pose; with `colours`, also the
  // known sample vertices each camera with a colour image sees (`visible`).
  void FindCorrespondences(const FrameObservation& observation, const Pose& pose,
                           std::vector<RimVertex>* rim, std::vector<OutlineMatch>* matches,
                           const SurfaceColours* colours = nullptr,
                           std::vector<ColourSample>* visible = nullptr) const;

  TrackerOptions options_;
  const Actor* actor_;
  const std::vector<Camera>* cameras_;
  PoseParameterization param_;
  ArticulatedModel model_;
  Pose base_;  // rotations of the joints that are not free
  std::vector<int> samples_;
  std::vector<int> arm_samples_;    // sample vertices of forearms and hands
  int trunk_from_ = -1, trunk_to_ = -1;  // the trunk capsule's joints (pelvis, neck)
  double trunk_radius_m_ = 0;
};

// Vertices spread over the surface: the vertex nearest each occupied voxel's centre.
std::vector<int> SampleSurfaceVertices(const Mesh& mesh, double spacing_m);

}  // namespace vbc
