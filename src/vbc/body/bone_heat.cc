#include "vbc/body/bone_heat.h"

#include <embree3/rtcore.h>
#include <fmt/format.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/parallel.h"
#include "vbc/util/timer.h"

namespace vbc {

void BoneHeatOptions::Check() const {
  if (!(heat_constant > 0) || !std::isfinite(heat_constant))
    VBC_THROW_INPUT("BoneHeatOptions.heat_constant = {}: must be finite and > 0", heat_constant);
  if (!(min_weight >= 0 && min_weight < 0.5))
    VBC_THROW_INPUT("BoneHeatOptions.min_weight = {}: must be in [0, 0.5)", min_weight);
  if (!(tie_tolerance >= 0 && tie_tolerance <= 0.1))
    VBC_THROW_INPUT("BoneHeatOptions.tie_tolerance = {}: must be in [0, 0.1]", tie_tolerance);
  if (!(leaf_bone_length >= 0) || !std::isfinite(leaf_bone_length))
    VBC_THROW_INPUT("BoneHeatOptions.leaf_bone_length = {}: must be finite and >= 0 metres",
                    leaf_bone_length);
  if (!(visibility_offset >= 0 && visibility_offset <= 0.01))
    VBC_THROW_INPUT("BoneHeatOptions.visibility_offset = {}: must be in [0, 0.01]",
                    visibility_offset);
  if (!(max_cotangent > 0) || !std::isfinite(max_cotangent))
    VBC_THROW_INPUT("BoneHeatOptions.max_cotangent = {}: must be finite and > 0", max_cotangent);
}

std::string BoneHeatSummary::ToString() const {
  return fmt::format(
      "bone heat: {} vertices ({} welded), {} faces ({} degenerate), {} bones ({} segments), "
      "{} vertices without a visible bone, {} tied, {} isolated, {} clamped edges; "
      "visibility {:.1f} ms, factorization {:.1f} ms, solves {:.1f} ms, total {:.1f} ms",
      num_vertices, num_welded_vertices, num_faces, num_degenerate_faces, num_bones,
      num_segments, num_no_visible_bone, num_tied_vertices, num_isolated_vertices,
      num_clamped_edges, visibility_ms, factorization_ms, solve_ms, total_ms);
}

std::vector<HeatBoneSegment> HeatBoneSegments(const BoneHeatOptions& options,
                                              const Skeleton& skeleton,
                                              const std::vector<Vec3d>& joint_tails_in_world) {
  skeleton.Validate();
  const int num_joints = skeleton.num_joints();
  if (!joint_tails_in_world.empty() && static_cast<int>(joint_tails_in_world.size()) != num_joints)
    VBC_THROW_INPUT("bone heat: {} joint tails given for a skeleton of {} joints (expected none "
                    "or one per joint, NaN = no tail)",
                    joint_tails_in_world.size(), num_joints);
  std::vector<bool> excluded(num_joints, false);
  for (const std::string& name : options.excluded_joints) {
    const int j = skeleton.FindJoint(name);
    if (j < 0)
      VBC_THROW_INPUT("BoneHeatOptions.excluded_joints: no joint named '{}' in the skeleton",
                      name);
    excluded[j] = true;
  }
  const std::vector<Vec3d> head = JointPositions(RestWorldFromJoint(skeleton));
  const std::vector<std::vector<int>> children = skeleton.Children();

  std::vector<HeatBoneSegment> segments;
  for (int j = 0; j < num_joints; ++j) {
    if (excluded[j]) continue;
    const bool has_tail =
        !joint_tails_in_world.empty() && joint_tails_in_world[j].allFinite();
    if (has_tail) {
      segments.push_back({j, head[j], joint_tails_in_world[j]});
    } else if (!children[j].empty()) {
      for (int c : children[j]) segments.push_back({j, head[j], head[c]});
    } else if (options.leaf_bone_length > 0 && skeleton.parents[j] >= 0) {
      // Leaf: continue the parent's direction (no bone when the parent coincides with it).
      const Vec3d dir = head[j] - head[skeleton.parents[j]];
      if (dir.norm() > 0)
        segments.push_back({j, head[j], head[j] + options.leaf_bone_length * dir.normalized()});
    }
  }
  return segments;
}

namespace {

// Closest point to p on segment [a, b] (a point when a == b).
inline Vec3d ClosestPointOnSegment(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a;
  const double len2 = ab.squaredNorm();
  if (!(len2 > 0)) return a;
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + t * ab;
}

// Embree scene of the welded rest surface for occlusion rays.
class OcclusionScene {
 public:
  OcclusionScene(const std::vector<Vec3d>& positions, const std::vector<Vec3i>& faces) {
    device_ = rtcNewDevice(nullptr);
    if (device_ == nullptr)
      throw LogicError(fmt::format("bone heat: rtcNewDevice failed (embree error {})",
                                   static_cast<int>(rtcGetDeviceError(nullptr))));
    scene_ = rtcNewScene(device_);
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
        positions.size()));
    for (size_t v = 0; v < positions.size(); ++v) {
      for (int k = 0; k < 3; ++k) vertices[3 * v + k] = static_cast<float>(positions[v][k]);
    }
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), faces.size()));
    for (size_t f = 0; f < faces.size(); ++f) {
      for (int k = 0; k < 3; ++k) indices[3 * f + k] = static_cast<unsigned>(faces[f][k]);
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene_, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene_);
    const RTCError error = rtcGetDeviceError(device_);
    if (error != RTC_ERROR_NONE)
      throw LogicError(fmt::format("bone heat: embree scene build failed (error {})",
                                   static_cast<int>(error)));
  }
  ~OcclusionScene() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  OcclusionScene(const OcclusionScene&) = delete;
  OcclusionScene& operator=(const OcclusionScene&) = delete;

  // True when the open segment from `from` to `to`, inset by `inset` metres at both ends,
  // crosses no triangle. Thread-safe.
  bool Visible(const Vec3d& from, const Vec3d& to, double inset) const {
    const Vec3d dir = to - from;
    const double len = dir.norm();
    if (len <= 2 * inset) return true;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay ray;
    ray.org_x = static_cast<float>(from.x());
    ray.org_y = static_cast<float>(from.y());
    ray.org_z = static_cast<float>(from.z());
    ray.dir_x = static_cast<float>(dir.x());
    ray.dir_y = static_cast<float>(dir.y());
    ray.dir_z = static_cast<float>(dir.z());
    ray.tnear = static_cast<float>(inset / len);  // t is in units of |dir| = len
    ray.tfar = static_cast<float>(1.0 - inset / len);
    ray.time = 0.f;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(scene_, &context, &ray);
    return ray.tfar >= 0.f;  // set to -inf on a hit
  }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

// Per welded vertex: the bones sharing p (up to kMaxTies) and the distance d_i.
constexpr int kMaxTies = 4;
struct NearestBones {
  std::array<int, kMaxTies> bones{};
  int count = 0;
  double distance = 0;
  bool visible = true;
};

}  // namespace

SkinWeights ComputeBoneHeatWeights(const BoneHeatOptions& options, const Mesh& rest_mesh,
                                   const Skeleton& skeleton,
                                   const std::vector<Vec3d>& joint_tails_in_world,
                                   BoneHeatSummary* summary) {
  Timer total_timer;
  options.Check();
  BoneHeatSummary local_summary;
  BoneHeatSummary& s = summary != nullptr ? *summary : local_summary;
  s = BoneHeatSummary();

  // --- Input checks.
  const int num_vertices = rest_mesh.num_vertices();
  if (num_vertices == 0) VBC_THROW_INPUT("bone heat: the rest mesh has no vertices");
  if (rest_mesh.num_faces() == 0) VBC_THROW_INPUT("bone heat: the rest mesh has no faces");
  for (int v = 0; v < num_vertices; ++v) {
    if (!rest_mesh.positions[v].allFinite())
      VBC_THROW_INPUT("bone heat: rest mesh vertex {} has a non-finite position ({}, {}, {})", v,
                      rest_mesh.positions[v].x(), rest_mesh.positions[v].y(),
                      rest_mesh.positions[v].z());
  }
  std::vector<int> weld = rest_mesh.weld;
  if (weld.empty()) {  // no weld map: every vertex is its own position
    weld.resize(num_vertices);
    std::iota(weld.begin(), weld.end(), 0);
  }
  {
    Mesh shape_only;  // Validate() checks sizes and index ranges; skip textures
    shape_only.positions = rest_mesh.positions;
    shape_only.faces = rest_mesh.faces;
    shape_only.weld = weld;
    shape_only.Validate();
  }
  const std::vector<HeatBoneSegment> segments =
      HeatBoneSegments(options, skeleton, joint_tails_in_world);
  if (segments.empty())
    VBC_THROW_INPUT("bone heat: no joint owns a bone (every joint is excluded, or only leaf "
                    "joints remain: give tails or leaf_bone_length > 0)");
  const int num_joints = skeleton.num_joints();
  const int num_segments = static_cast<int>(segments.size());

  // Bones = joints owning segments; one solve each.
  std::vector<int> bone_of_joint(num_joints, -1);
  std::vector<int> joint_of_bone;
  std::vector<int> bone_of_segment(num_segments);
  for (int k = 0; k < num_segments; ++k) {
    const int j = segments[k].joint;
    if (bone_of_joint[j] < 0) {
      bone_of_joint[j] = static_cast<int>(joint_of_bone.size());
      joint_of_bone.push_back(j);
    }
    bone_of_segment[k] = bone_of_joint[j];
  }
  const int num_bones = static_cast<int>(joint_of_bone.size());

  // --- Welded positions and faces.
  const int num_welded = 1 + *std::max_element(weld.begin(), weld.end());
  std::vector<Vec3d> welded(num_welded, Vec3d::Zero());
  std::vector<bool> seen(num_welded, false);
  for (int v = 0; v < num_vertices; ++v) {
    if (!seen[weld[v]]) welded[weld[v]] = rest_mesh.positions[v].cast<double>();
    seen[weld[v]] = true;
  }
  AlignedBox3 box;
  for (const Vec3d& p : welded) box.Extend(p);
  const double diagonal = std::max(box.Size().norm(), 1e-12);

  std::vector<Vec3i> faces;
  faces.reserve(rest_mesh.faces.size());
  for (const Vec3i& f : rest_mesh.faces) {
    const Vec3i w(weld[f[0]], weld[f[1]], weld[f[2]]);
    const Vec3d e1 = welded[w[1]] - welded[w[0]];
    const Vec3d e2 = welded[w[2]] - welded[w[0]];
    const double longest2 =
        std::max({e1.squaredNorm(), e2.squaredNorm(), (e2 - e1).squaredNorm()});
    const bool repeated = w[0] == w[1] || w[1] == w[2] || w[0] == w[2];
    if (repeated || !(e1.cross(e2).norm() > 1e-12 * longest2)) {
      ++s.num_degenerate_faces;
      continue;
    }
    faces.push_back(w);
  }
  s.num_vertices = num_vertices;
  s.num_welded_vertices = num_welded;
  s.num_faces = rest_mesh.num_faces();
  s.num_segments = num_segments;
  s.num_bones = num_bones;
  if (faces.empty())
    VBC_THROW_INPUT("bone heat: all {} faces of the rest mesh are degenerate", s.num_faces);

  // --- Nearest visible bone per welded vertex (paper §4: "the nearest bone visible from it").
  std::vector<NearestBones> nearest(num_welded);
  {
    ScopedTimer timer(&s.visibility_ms);
    const OcclusionScene scene(welded, faces);
    const double inset = options.visibility_offset * diagonal;
    struct Scratch {
      std::vector<double> distance;
      std::vector<Vec3d> closest;
      std::vector<int> order;
    };
    ThreadLocal<Scratch> scratch;
    ParallelForRange(num_welded, 128, [&](int64_t begin, int64_t end) {
      Scratch& sc = scratch.local();
      sc.distance.resize(num_segments);
      sc.closest.resize(num_segments);
      sc.order.resize(num_segments);
      for (int64_t i = begin; i < end; ++i) {
        const Vec3d& p = welded[i];
        for (int k = 0; k < num_segments; ++k) {
          sc.closest[k] =
              ClosestPointOnSegment(p, segments[k].head_in_world, segments[k].tail_in_world);
          sc.distance[k] = (sc.closest[k] - p).norm();
        }
        std::iota(sc.order.begin(), sc.order.end(), 0);
        std::sort(sc.order.begin(), sc.order.end(),
                  [&](int a, int b) { return sc.distance[a] < sc.distance[b]; });
        auto visible = [&](int k) {
          return !options.test_visibility || scene.Visible(p, sc.closest[k], inset);
        };
        // The first visible segment in order of distance; else the nearest one.
        int first = -1;
        for (int r = 0; r < num_segments && first < 0; ++r) {
          if (visible(sc.order[r])) first = r;
        }
        NearestBones& nb = nearest[i];
        nb.visible = first >= 0;
        if (first < 0) first = 0;
        const int best = sc.order[first];
        nb.distance = sc.distance[best];
        nb.bones[0] = bone_of_segment[best];
        nb.count = 1;
        // Ties: later segments at (nearly) the same distance that are visible too.
        const double tie_limit = nb.distance * (1 + options.tie_tolerance) + 1e-12 * diagonal;
        for (int r = first + 1; r < num_segments && sc.distance[sc.order[r]] <= tie_limit; ++r) {
          const int k = sc.order[r];
          const int bone = bone_of_segment[k];
          if (std::find(nb.bones.begin(), nb.bones.begin() + nb.count, bone) !=
              nb.bones.begin() + nb.count)
            continue;
          if (nb.count < kMaxTies && (!nb.visible || visible(k))) nb.bones[nb.count++] = bone;
        }
      }
    });
  }
  for (const NearestBones& nb : nearest) {
    if (!nb.visible) ++s.num_no_visible_bone;
    if (nb.count > 1) ++s.num_tied_vertices;
  }
  if (s.num_no_visible_bone > 0)
    VBC_LOG_WARN("bone heat: {} of {} vertices see no bone; they use the nearest bone",
                 s.num_no_visible_bone, num_welded);

  // --- System matrix A = L + M H (symmetric positive definite) and rhs scale M H.
  using SparseMatrix = Eigen::SparseMatrix<double>;
  Eigen::VectorXd rhs_scale(num_welded);
  Eigen::SimplicialLDLT<SparseMatrix> solver;
  {
    ScopedTimer timer(&s.factorization_ms);
    // Cotangent edge weights ½(cot α + cot β), accumulated on the upper triangle.
    std::vector<Eigen::Triplet<double>> edge_triplets;
    edge_triplets.reserve(3 * faces.size());
    std::vector<double> mass(num_welded, 0.0);
    for (const Vec3i& f : faces) {
      const double double_area =
          (welded[f[1]] - welded[f[0]]).cross(welded[f[2]] - welded[f[0]]).norm();
      for (int c = 0; c < 3; ++c) {
        const int i = f[c], a = f[(c + 1) % 3], b = f[(c + 2) % 3];
        const Vec3d e1 = welded[a] - welded[i];
        const Vec3d e2 = welded[b] - welded[i];
        const double cot =
            std::clamp(e1.dot(e2) / double_area, -options.max_cotangent, options.max_cotangent);
        edge_triplets.emplace_back(std::min(a, b), std::max(a, b), 0.5 * cot);
        mass[i] += double_area / 6.0;  // one third of the triangle's area
      }
    }
    SparseMatrix edges(num_welded, num_welded);
    edges.setFromTriplets(edge_triplets.begin(), edge_triplets.end());
    edge_triplets.clear();
    edge_triplets.shrink_to_fit();

    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(2 * edges.nonZeros() + num_welded);
    Eigen::VectorXd diagonal_entries = Eigen::VectorXd::Zero(num_welded);
    for (int col = 0; col < edges.outerSize(); ++col) {
      for (SparseMatrix::InnerIterator it(edges, col); it; ++it) {
        double w = it.value();
        if (w < 0) {  // non-Delaunay edge: keep the maximum principle
          w = 0;
          ++s.num_clamped_edges;
        }
        if (w == 0) continue;
        triplets.emplace_back(it.row(), it.col(), -w);
        triplets.emplace_back(it.col(), it.row(), -w);
        diagonal_entries[it.row()] += w;
        diagonal_entries[it.col()] += w;
      }
    }
    // H_ii = c / d_i²; d_i floored so a vertex on a bone does not make A singular-looking.
    const double min_distance = 1e-4 * diagonal;
    for (int i = 0; i < num_welded; ++i) {
      const double d = std::max(nearest[i].distance, min_distance);
      const double heat = options.heat_constant / (d * d);
      if (mass[i] > 0) {
        rhs_scale[i] = mass[i] * heat;
      } else {  // in no face: decoupled, w = p
        rhs_scale[i] = 1.0;
        ++s.num_isolated_vertices;
      }
      triplets.emplace_back(i, i, diagonal_entries[i] + rhs_scale[i]);
    }
    SparseMatrix system(num_welded, num_welded);
    system.setFromTriplets(triplets.begin(), triplets.end());
    solver.compute(system);
    if (solver.info() != Eigen::Success)
      throw LogicError(fmt::format("bone heat: LDLT of the {}x{} heat system failed (info {})",
                                   num_welded, num_welded, static_cast<int>(solver.info())));
  }

  // --- One solve per bone: w_b = A⁻¹ (M H p_b), clamped to [0, 1].
  Eigen::MatrixXd bone_weights(num_welded, num_bones);
  {
    ScopedTimer timer(&s.solve_ms);
    ParallelFor(num_bones, [&](int64_t b) {
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(num_welded);
      for (int i = 0; i < num_welded; ++i) {
        const NearestBones& nb = nearest[i];
        for (int t = 0; t < nb.count; ++t) {
          if (nb.bones[t] == b) rhs[i] = rhs_scale[i] / nb.count;
        }
      }
      bone_weights.col(b) = solver.solve(rhs).cwiseMax(0.0).cwiseMin(1.0);
    });
  }

  // --- Top kMaxInfluences per welded vertex, renormalized; copied to every split vertex.
  std::vector<std::array<int, kMaxInfluences>> welded_joints(num_welded);
  std::vector<std::array<float, kMaxInfluences>> welded_weights(num_welded);
  ThreadLocal<std::vector<double>> dense_scratch(std::vector<double>(num_joints, 0.0));
  ParallelForRange(num_welded, 1024, [&](int64_t begin, int64_t end) {
    std::vector<double>& dense = dense_scratch.local();
    for (int64_t i = begin; i < end; ++i) {
      for (int b = 0; b < num_bones; ++b) dense[joint_of_bone[b]] = bone_weights(i, b);
      SetInfluencesFromDense(dense.data(), num_joints, joint_of_bone[nearest[i].bones[0]],
                             options.min_weight, &welded_joints[i], &welded_weights[i]);
    }
  });
  SkinWeights result;
  result.joints.resize(num_vertices);
  result.weights.resize(num_vertices);
  for (int v = 0; v < num_vertices; ++v) {
    result.joints[v] = welded_joints[weld[v]];
    result.weights[v] = welded_weights[weld[v]];
  }
  s.total_ms = total_timer.ElapsedMs();
  VBC_LOG_INFO("{}", s.ToString());
  return result;
}

}  // namespace vbc
