// Soft ground shadows of the query mesh (paper §6: several lights, 8): the shadow caster
// flattened onto the floor along each of `lights` directions spread around the main light,
// rasterized in the target camera at its resolution; the penumbra is the lights' spread alone.
#pragma once

#include <opencv2/core.hpp>

#include "vbc/synthesis/mesh_view.h"
#include "vbc/synthesis/shadow_caster.h"
#include "vbc/synthesis/synth_options.h"

namespace vbc::synthesis {

// Per pixel of `target` (the query mesh in the target camera), the share of the lights whose
// shadow covers the floor there, CV_32FC1 in [0, 1] (all 0 without lights).
cv::Mat GroundShadows(const ShadowOptions& shadows, const SceneOptions& scene, const ShadowCaster& caster,
                      const MeshView& target);

}  // namespace vbc::synthesis
