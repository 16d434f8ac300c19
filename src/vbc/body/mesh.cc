#include "vbc/body/mesh.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>

#include "vbc/util/exception.h"

namespace vbc {

int Mesh::num_welded() const {
  return weld.empty() ? 0 : 1 + *std::max_element(weld.begin(), weld.end());
}

void Mesh::Validate() const {
  const size_t n = positions.size();
  if (!normals.empty()) VBC_CHECK_EQ(normals.size(), n);
  if (!uvs.empty()) VBC_CHECK_EQ(uvs.size(), n);
  VBC_CHECK_EQ(weld.size(), n);
  if (!face_materials.empty()) VBC_CHECK_EQ(face_materials.size(), faces.size());
  for (const Vec3i& f : faces) {
    for (int k = 0; k < 3; ++k) {
      VBC_CHECK_GE(f[k], 0);
      VBC_CHECK_LT(f[k], static_cast<int>(n));
    }
  }
  for (int m : face_materials) {
    VBC_CHECK_GE(m, 0);
    VBC_CHECK_LT(m, static_cast<int>(std::max<size_t>(materials.size(), 1)));
  }
}

std::vector<Vec3f> ComputeVertexNormals(const std::vector<Vec3f>& positions,
                                        const std::vector<Vec3i>& faces,
                                        const std::vector<int>& weld) {
  const int num_welded = weld.empty() ? 0 : 1 + *std::max_element(weld.begin(), weld.end());
  std::vector<Vec3f> welded_normals(num_welded, Vec3f::Zero());
  for (const Vec3i& f : faces) {
    // Cross product length = 2 * area: area weighting for free.
    const Vec3f n = (positions[f[1]] - positions[f[0]]).cross(positions[f[2]] - positions[f[0]]);
    for (int k = 0; k < 3; ++k) welded_normals[weld[f[k]]] += n;
  }
  std::vector<Vec3f> normals(positions.size());
  for (size_t v = 0; v < positions.size(); ++v) {
    const Vec3f& n = welded_normals[weld[v]];
    const float len = n.norm();
    normals[v] = len > 0 ? Vec3f(n / len) : Vec3f(0, 1, 0);
  }
  return normals;
}

std::vector<int> WeldByPosition(const std::vector<Vec3f>& positions, float tolerance) {
  // Hash on a grid of cell size `tolerance`; compare against the 27 neighbouring cells.
  const float cell = std::max(tolerance, 1e-9f);
  auto key = [&](int x, int y, int z) {
    return (static_cast<int64_t>(x) * 73856093) ^ (static_cast<int64_t>(y) * 19349663) ^
           (static_cast<int64_t>(z) * 83492791);
  };
  std::unordered_multimap<int64_t, int> grid;
  std::vector<int> weld(positions.size(), -1);
  int next = 0;
  std::vector<int> representative;
  for (size_t v = 0; v < positions.size(); ++v) {
    const Vec3f& p = positions[v];
    const int cx = static_cast<int>(std::floor(p.x() / cell));
    const int cy = static_cast<int>(std::floor(p.y() / cell));
    const int cz = static_cast<int>(std::floor(p.z() / cell));
    int found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          auto range = grid.equal_range(key(cx + dx, cy + dy, cz + dz));
          for (auto it = range.first; it != range.second; ++it) {
            if ((positions[representative[it->second]] - p).norm() <= tolerance) {
              found = it->second;
              break;
            }
          }
        }
    if (found < 0) {
      found = next++;
      representative.push_back(static_cast<int>(v));
      grid.emplace(key(cx, cy, cz), found);
    }
    weld[v] = found;
  }
  return weld;
}

AlignedBox3 BoundingBox(const std::vector<Vec3f>& positions) {
  AlignedBox3 box;
  for (const Vec3f& p : positions) box.Extend(p.cast<double>());
  return box;
}

std::vector<uint8_t> ClosedSurfaceFaces(const Mesh& mesh) {
  auto welded = [&](int v) { return mesh.weld.empty() ? v : mesh.weld[v]; };
  const int num_points = mesh.weld.empty() ? mesh.num_vertices() : mesh.num_welded();
  // Connected components over welded vertices (union-find with path halving).
  std::vector<int> parent(num_points);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const Vec3i& f : mesh.faces) {
    for (int k = 1; k < 3; ++k) parent[find(welded(f[k]))] = find(welded(f[0]));
  }
  // Directed edge counts; a component is open where an edge is repeated or has no reverse.
  std::map<std::pair<int, int>, int> edges;
  for (const Vec3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const int a = welded(f[k]), b = welded(f[(k + 1) % 3]);
      if (a != b) ++edges[{a, b}];
    }
  }
  std::vector<uint8_t> open(num_points, 0);
  for (const auto& [edge, count] : edges) {
    const auto reverse = edges.find({edge.second, edge.first});
    if (count != 1 || reverse == edges.end() || reverse->second != 1) open[find(edge.first)] = 1;
  }
  std::vector<uint8_t> closed(mesh.faces.size());
  for (size_t i = 0; i < mesh.faces.size(); ++i) closed[i] = !open[find(welded(mesh.faces[i][0]))];
  return closed;
}

}  // namespace vbc
