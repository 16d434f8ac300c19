// The direction of a capture's main light, from the shadows the actor casts on the floor
// (DESIGN.md §10: nothing of the virtual studio in synthesis). For a distant light L (a unit
// vector toward it), a body point p casts its shadow at p - ((p_y - floor) / L_y) L; the shadow's
// centroid is about the projection of the body's centroid P, so L points from the shadow's
// centroid S on the floor to P: L = (P - S) / |P - S|.
//
// Per time step, every camera's shadow pixels (segment_view.h: the plate darkened, outside the
// mask) are cast onto the floor plane, onto a grid of floor cells; a cell at least two cameras
// see in shadow is shadow. Its centroid and the tracked mesh's centroid give one direction per
// time step (its vote); the estimate is their median (per component, renormalized), with the
// spread. Votes are kept per sequence (vbc db segment's records), so that the estimate over a
// run's sequences does not depend on how they were split into shards.
#pragma once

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

// What one time step says of the light: the floor it stood on (its lowest vertex) and, when it
// cast enough shadow (min_cells), the direction toward the light (unit) from the shadow's centroid
// to the mesh's.
struct ShadowLightVote {
  double lowest_y = 0;
  std::optional<Vec3d> to_light;
};

// One time step: the posed mesh's vertices (world) and each camera's shadow mask (CV_8UC1, the
// camera's size; empty = none); nullopt without vertices. Thread-safe (a pure function).
std::optional<ShadowLightVote> VoteForShadowLight(const ShadowLightOptions& options,
                                                  const std::vector<Vec3f>& vertices_in_world,
                                                  const std::vector<Camera>& cameras,
                                                  const std::vector<cv::Mat>& shadows);

// The direction toward the light (unit, y > 0) from the votes of a capture's time steps, in any
// order, or nullopt when no time step had enough shadow. The floor is the lowest of all; only
// votes whose lowest vertex is within 3 cm of it (the actor standing on the floor) count.
// `summary` (may be null) receives direction, time_steps, spread_deg, floor_y.
std::optional<Vec3d> EstimateShadowLight(const std::vector<ShadowLightVote>& votes, Json* summary = nullptr);

// Votes as JSON, [[lowest_y, x, y, z] or [lowest_y], ...] (doubles round-trip exactly), and back;
// InputError naming `source` when malformed.
Json ShadowLightVotesToJson(const std::vector<ShadowLightVote>& votes);
std::vector<ShadowLightVote> ShadowLightVotesFromJson(const Json& json, const std::string& source);

}  // namespace vbc
