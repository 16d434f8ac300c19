// Preview contact sheets: the actor posed by a motion, shaded with its texture, one cell per
// selected frame, over a checkered floor (so foot contact and travel are visible).
#pragma once

#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>

#include "vbc/body/actor.h"
#include "vbc/camera/camera_path.h"
#include "vbc/motion/motion.h"

namespace vbc {

enum class PreviewView { kFront, kBack, kLeft, kRight, kThreeQuarter };
std::string ToString(PreviewView view);
// Throws InputError listing the accepted names.
PreviewView PreviewViewFromString(const std::string& name);

enum class PreviewShading { kTexture, kBodyParts, kWeights };
std::string ToString(PreviewShading shading);
PreviewShading PreviewShadingFromString(const std::string& name);

struct PreviewOptions {
  // Frames of the (retargeted) motion, "a:b:step"; empty = about 12 frames spread over the clip.
  std::string frames;
  // Cell size in pixels; each >= 32.
  int cell_width = 300;
  int cell_height = 420;
  // Cells per row; >= 1.
  int columns = 6;
  // Tracking view around the actor's root (ignored when camera_path is set).
  PreviewView view = PreviewView::kFront;
  // Distance of the tracking camera from the root, metres; > 0.
  double distance_m = 3.6;
  // Vertical field of view of the tracking camera, degrees, in (1, 179).
  double fov_deg = 36;
  // A camera path evaluated at each frame's time instead of the tracking view.
  std::optional<CameraPath> camera_path;
  PreviewShading shading = PreviewShading::kTexture;
  // Draw the skeleton's bones on top.
  bool draw_skeleton = false;
  // Supersampling factor of the rasterizer (anti-aliasing); 1..4.
  int supersample = 2;
  // No progress output.
  bool quiet = false;
  void Check() const;
};

struct PreviewSummary {
  int cells = 0;
  std::vector<int> frames;
  // Lowest vertex height over the shown frames (feet-on-floor check), metres.
  double min_vertex_height_m = 0;
  double ms = 0;
};

// `motion` must already be on the actor's skeleton (RetargetMotion). Returns BGR 8-bit.
cv::Mat RenderPreviewSheet(const PreviewOptions& options, const Actor& actor, const Motion& motion,
                           PreviewSummary* summary);

// One shaded image of the actor in `pose` seen by `camera` (BGR 8-bit), over the floor.
cv::Mat RenderActorImage(const Actor& actor, const Pose& pose, const Camera& camera,
                         PreviewShading shading, int supersample, bool draw_skeleton);

}  // namespace vbc
