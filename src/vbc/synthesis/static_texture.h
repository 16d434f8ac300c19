// F_static (paper §6; DESIGN.md §5.3): the query mesh projectively textured from all cameras of
// the first database frame, each camera only inside its eroded mask and where it sees the point;
// per point the medoid of a few cameras' colours (StaticOptions::vote), so one camera's tracking
// error is outvoted; points no camera sees take the nearest sampled pixel of their own body part.
// Colours are relit from the first frame's pose to the target's.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/database/catalog.h"
#include "vbc/synthesis/synth_context.h"

namespace vbc::synthesis {

class StaticTexture {
 public:
  // From frame 0 of `first` (the database's first sequence) in every camera. InputError when that
  // frame has no tracked pose or a mask of another size than its camera.
  StaticTexture(const SynthContext& ctx, const SequenceInfo& first);

  // F_static in the target: colours (CV_8UC3) and `valid` (CV_8UC1, 255 = coloured) over the
  // query mesh's pixels.
  cv::Mat Render(const SynthContext& ctx, const TargetView& tv, cv::Mat* valid) const;

 private:
  std::vector<Vec3f> positions_;   // the first frame's mesh, posed, world
  std::vector<Vec3f> irradiance_;  // per vertex of it (relighting)
  // Per facet, the cameras that saw it, best first (ranks_ entries, -1 after the last).
  std::vector<int8_t> ranked_cameras_;
  int ranks_ = 0;
  std::vector<cv::Mat> images_;
  std::vector<cv::Mat> masks_;  // per camera, the first frame's mask eroded like the warps' masks
  std::vector<cv::Mat> clean_;  // the same without deghosting's band
  std::vector<cv::Mat> edge_distance_;  // per camera, CV_32F pixels to the nearest occlusion edge
  std::vector<std::vector<float>> depth_;  // per camera, the first frame's z-buffer
};

}  // namespace vbc::synthesis
