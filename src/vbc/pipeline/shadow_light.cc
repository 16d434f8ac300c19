#include "vbc/pipeline/shadow_light.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "vbc/util/exception.h"

namespace vbc {

std::optional<ShadowLightVote> VoteForShadowLight(const ShadowLightOptions& options, const std::vector<Vec3f>& vertices,
                                                  const std::vector<Camera>& cameras, const std::vector<cv::Mat>& shadows) {
  if (vertices.empty()) return std::nullopt;
  struct {
    Vec3d centroid = Vec3d::Zero();  // the mesh's
    double lowest_y = 0;
    std::vector<Vec2d> shadow_xz;    // shadow cells' centres on the floor
  } step;
  step.lowest_y = vertices[0].y();
  for (const Vec3f& v : vertices) {
    step.centroid += v.cast<double>();
    step.lowest_y = std::min(step.lowest_y, static_cast<double>(v.y()));
  }
  step.centroid /= static_cast<double>(vertices.size());
  // Shadow pixels onto the plane through the lowest vertex (the floor is settled in Estimate,
  // from all time steps; here each pixel's cell on this step's plane).
  const double floor = step.lowest_y;
  // A dense grid of the floor cells within reach (cells are floor(world / cell_m), as in world
  // coordinates): per cell, the cameras that see it in shadow.
  const int x0 = static_cast<int>(std::floor((step.centroid.x() - options.reach_m) / options.cell_m));
  const int z0 = static_cast<int>(std::floor((step.centroid.z() - options.reach_m) / options.cell_m));
  const int side = static_cast<int>(std::ceil(2 * options.reach_m / options.cell_m)) + 2;
  std::vector<uint8_t> votes(static_cast<size_t>(side) * side, 0);
  std::vector<int> seen(votes.size(), -1);  // the last camera that voted for the cell
  for (size_t c = 0; c < cameras.size() && c < shadows.size(); ++c) {
    if (shadows[c].empty()) continue;
    const Camera& camera = cameras[c];
    const Vec3d origin = camera.CenterInWorld();
    for (int y = 0; y < shadows[c].rows; ++y) {
      const uint8_t* row = shadows[c].ptr<uint8_t>(y);
      for (int x = 0; x < shadows[c].cols; ++x) {
        if (!row[x]) continue;
        const Vec3d d = camera.UnprojectDirection(Vec2d(x, y));
        if (d.y() > -1e-6) continue;  // the ray does not reach the floor
        const double t = (floor - origin.y()) / d.y();
        if (t <= 0) continue;
        const Vec3d p = origin + t * d;
        if (std::hypot(p.x() - step.centroid.x(), p.z() - step.centroid.z()) > options.reach_m) continue;
        const int ix = static_cast<int>(std::floor(p.x() / options.cell_m)) - x0;
        const int iz = static_cast<int>(std::floor(p.z() / options.cell_m)) - z0;
        if (ix < 0 || iz < 0 || ix >= side || iz >= side) continue;
        const size_t cell = static_cast<size_t>(iz) * side + ix;
        if (seen[cell] != static_cast<int>(c)) {
          seen[cell] = static_cast<int>(c);
          votes[cell] = static_cast<uint8_t>(std::min(255, votes[cell] + 1));
        }
      }
    }
  }
  for (int iz = 0; iz < side; ++iz) {
    for (int ix = 0; ix < side; ++ix) {
      if (votes[static_cast<size_t>(iz) * side + ix] >= options.min_cameras_per_cell)
        step.shadow_xz.emplace_back((x0 + ix + 0.5) * options.cell_m, (z0 + iz + 0.5) * options.cell_m);
    }
  }
  // The step's vote: from its shadow's centroid to the mesh's.
  ShadowLightVote vote;
  vote.lowest_y = step.lowest_y;
  if (static_cast<int>(step.shadow_xz.size()) < options.min_cells) return vote;
  Vec2d mean = Vec2d::Zero();
  for (const Vec2d& p : step.shadow_xz) mean += p;
  mean /= static_cast<double>(step.shadow_xz.size());
  const Vec3d shadow(mean.x(), step.lowest_y, mean.y());
  const Vec3d d = step.centroid - shadow;
  if (d.y() > 0 && d.norm() > 1e-6) vote.to_light = d.normalized();
  return vote;
}

std::optional<Vec3d> EstimateShadowLight(const std::vector<ShadowLightVote>& votes, Json* summary) {
  double floor = std::numeric_limits<double>::infinity();
  for (const ShadowLightVote& v : votes) floor = std::min(floor, v.lowest_y);
  std::vector<Vec3d> directions;
  for (const ShadowLightVote& v : votes)
    if (v.to_light && v.lowest_y <= floor + 0.03) directions.push_back(*v.to_light);
  if (summary != nullptr) *summary = Json{{"time_steps", directions.size()}, {"floor_y", std::isfinite(floor) ? floor : 0.0}};
  if (directions.empty()) return std::nullopt;
  Vec3d median;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> v;
    for (const Vec3d& d : directions) v.push_back(d[k]);
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    median[k] = v[v.size() / 2];
  }
  median.normalize();
  std::vector<double> angles;
  for (const Vec3d& d : directions) angles.push_back(std::acos(std::clamp(d.dot(median), -1.0, 1.0)) * 180 / M_PI);
  std::sort(angles.begin(), angles.end());
  if (summary != nullptr) {
    (*summary)["direction"] = {median.x(), median.y(), median.z()};
    (*summary)["spread_deg"] = angles[angles.size() / 2];  // median angle from the estimate
  }
  return median;
}

Json ShadowLightVotesToJson(const std::vector<ShadowLightVote>& votes) {
  Json json = Json::array();
  for (const ShadowLightVote& v : votes) {
    Json vote = Json::array({v.lowest_y});
    if (v.to_light)
      for (int k = 0; k < 3; ++k) vote.push_back((*v.to_light)[k]);
    json.push_back(std::move(vote));
  }
  return json;
}

std::vector<ShadowLightVote> ShadowLightVotesFromJson(const Json& json, const std::string& source) {
  if (!json.is_array()) throw InputError(source, "shadow_votes", "expected an array of votes");
  std::vector<ShadowLightVote> votes;
  for (size_t i = 0; i < json.size(); ++i) {
    const Json& v = json[i];
    const bool numbers = v.is_array() && std::all_of(v.begin(), v.end(), [](const Json& x) { return x.is_number(); });
    if (!numbers || (v.size() != 1 && v.size() != 4))
      throw InputError(source, fmt::format("shadow_votes[{}]", i), "expected [lowest_y] or [lowest_y, x, y, z]");
    ShadowLightVote vote;
    vote.lowest_y = v[0].get<double>();
    if (v.size() == 4) vote.to_light = Vec3d(v[1].get<double>(), v[2].get<double>(), v[3].get<double>());
    votes.push_back(vote);
  }
  return votes;
}

}  // namespace vbc
