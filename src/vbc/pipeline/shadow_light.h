// The direction of a capture's main light, from the shadows the actor casts on the floor
// (DESIGN.md §10: nothing of the virtual studio in synthesis). For a distant light L (a unit
// vector toward it), a body point p casts its shadow at p - ((p_y - floor) / L_y) L; the shadow's
// centroid is about the projection of the body's centroid P, so L points from the shadow's
// centroid S on the floor to P: L = (P - S) / |P - S|.
//
// Per time step, every camera's shadow pixels (segment_view.h: the plate darkened, outside the
// mask) are cast onto the floor plane, onto a grid of floor cells; a cell at least two cameras
// see in shadow is shadow. Its centroid and the tracked mesh's centroid give one direction per
// time step; the estimate is their median (per component, renormalized), with the spread.
#pragma once

#include <mutex>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/body/actor.h"
#include "vbc/camera/camera.h"
#include "vbc/geometry/types.h"
#include "vbc/util/json_io.h"

namespace vbc {

struct ShadowLightOptions {
  double cell_m = 0.02;          // floor cell size, metres, > 0
  double reach_m = 4.0;          // cells up to this far from the actor's centroid, metres, > 0
  int min_cells = 50;            // a time step needs this many shadow cells to vote, >= 1
  int min_cameras_per_cell = 2;  // cameras that must see a cell in shadow, >= 1
};

// Accumulates the time steps of one capture.
class ShadowLightEstimator {
 public:
  explicit ShadowLightEstimator(ShadowLightOptions options = {}) : options_(options) {}
  ShadowLightEstimator(const ShadowLightEstimator&) = delete;
  ShadowLightEstimator& operator=(const ShadowLightEstimator&) = delete;

  // One time step: the posed mesh's vertices (world) and each camera's shadow mask (CV_8UC1, the
  // camera's size; empty = none). The floor is the plane through the lowest vertex; only time
  // steps whose lowest vertex is within 3 cm of the lowest of all (the actor standing on the
  // floor) vote. Thread-safe.
  void Add(const std::vector<Vec3f>& vertices_in_world, const std::vector<Camera>& cameras,
           const std::vector<cv::Mat>& shadows);

  // The direction toward the light (unit, y > 0), or nullopt when no time step had enough
  // shadow. `summary` (may be null) receives direction, time_steps, spread_deg, floor_y.
  std::optional<Vec3d> Estimate(Json* summary = nullptr) const;

 private:
  struct Step {
    Vec3d centroid;                 // the mesh's
    std::vector<Vec2d> shadow_xz;   // shadow cells' centres on the floor
    double lowest_y = 0;
  };
  ShadowLightOptions options_;
  mutable std::mutex mutex_;
  std::vector<Step> steps_;
};

}  // namespace vbc
