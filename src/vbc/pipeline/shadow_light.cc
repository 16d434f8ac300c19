#include "vbc/pipeline/shadow_light.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vbc {

void ShadowLightEstimator::Add(const std::vector<Vec3f>& vertices, const std::vector<Camera>& cameras,
                               const std::vector<cv::Mat>& shadows) {
  if (vertices.empty()) return;
  Step step;
  step.centroid = Vec3d::Zero();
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
  const int x0 = static_cast<int>(std::floor((step.centroid.x() - options_.reach_m) / options_.cell_m));
  const int z0 = static_cast<int>(std::floor((step.centroid.z() - options_.reach_m) / options_.cell_m));
  const int side = static_cast<int>(std::ceil(2 * options_.reach_m / options_.cell_m)) + 2;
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
        if (std::hypot(p.x() - step.centroid.x(), p.z() - step.centroid.z()) > options_.reach_m) continue;
        const int ix = static_cast<int>(std::floor(p.x() / options_.cell_m)) - x0;
        const int iz = static_cast<int>(std::floor(p.z() / options_.cell_m)) - z0;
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
      if (votes[static_cast<size_t>(iz) * side + ix] >= options_.min_cameras_per_cell)
        step.shadow_xz.emplace_back((x0 + ix + 0.5) * options_.cell_m, (z0 + iz + 0.5) * options_.cell_m);
    }
  }
  std::lock_guard lock(mutex_);
  steps_.push_back(std::move(step));
}

std::optional<Vec3d> ShadowLightEstimator::Estimate(Json* summary) const {
  std::lock_guard lock(mutex_);
  double floor = std::numeric_limits<double>::infinity();
  for (const Step& s : steps_) floor = std::min(floor, s.lowest_y);
  std::vector<Vec3d> directions;
  for (const Step& s : steps_) {
    if (static_cast<int>(s.shadow_xz.size()) < options_.min_cells || s.lowest_y > floor + 0.03) continue;
    Vec2d mean = Vec2d::Zero();
    for (const Vec2d& p : s.shadow_xz) mean += p;
    mean /= static_cast<double>(s.shadow_xz.size());
    const Vec3d shadow(mean.x(), s.lowest_y, mean.y());
    const Vec3d d = s.centroid - shadow;
    if (d.y() > 0 && d.norm() > 1e-6) directions.push_back(d.normalized());
  }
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

}  // namespace vbc
