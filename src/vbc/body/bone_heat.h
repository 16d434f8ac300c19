// Bone-heat skin weights (Baran and Popović 2007, "Automatic rigging and animation of 3D
// characters", §4; DESIGN.md §3).
//
// For every bone j solve
//     (−Δ + H) w_j = H p_j
// on the rest surface, where Δ is the cotangent Laplacian, H_ii = c / d_i² with d_i the distance
// from vertex i to the nearest bone VISIBLE from it, and p_j,i = 1 when bone j is that bone (1/k
// when k bones tie within `tie_tolerance`). One sparse factorization, one solve per bone.
//
// Conventions:
//  - Bones are segments in world space at rest (RestWorldFromJoint). A joint owns the segments
//    from its head to each child's head; an explicit tail (joint_tails_in_world[j], not NaN)
//    replaces them by the single segment head → tail. A leaf joint without a tail owns a segment
//    of `leaf_bone_length` metres continuing its parent's direction, or no bone when that is 0
//    (the default: end sites and toes then take their parent's weight). Zero-length segments
//    (CMU's Hips → LHipJoint) are points and are legal.
//  - Excluded joints own no bone: they neither attract vertices nor receive weight. Exclude the
//    CMU pelvis connectors (LHipJoint, RHipJoint) so the hips do not split along them.
//  - The system is solved in the symmetric form (L + M H) w_j = M H p_j with L the cotangent
//    stiffness matrix (edge weight ½(cot α + cot β)) and M the lumped (barycentric) vertex areas,
//    i.e. Δ = −M⁻¹ L as in Meyer et al. 2003. Both sides scale as 1/length², so the result does not
//    depend on the mesh's units and c keeps the paper's meaning (c = 1).
//  - Everything runs on WELDED positions (Mesh::weld), so UV seams do not cut the Laplacian; the
//    weights are then copied to every split vertex.
#pragma once

#include <string>
#include <vector>

#include "vbc/body/mesh.h"
#include "vbc/body/skeleton.h"
#include "vbc/body/skinning.h"
#include "vbc/geometry/types.h"

namespace vbc {

struct BoneHeatOptions {
  // c in H_ii = c / d_i² (paper §4: c = 1). Larger = stiffer, more rigid-looking weights. > 0.
  double heat_constant = 1.0;
  // Weights at or below this are dropped before keeping the kMaxInfluences largest. [0, 0.5).
  double min_weight = 0.01;
  // Bones whose distance is within this relative margin of the nearest share p equally (paper:
  // "if the shortest distance is achieved by k bones, p = 1/k"). [0, 0.1].
  double tie_tolerance = 1e-4;
  // Length of the bone a leaf joint without a tail owns, metres; 0 = no bone. >= 0.
  double leaf_bone_length = 0.0;
  // Ray inset at both ends of the visibility ray, as a fraction of the mesh's bounding-box
  // diagonal (so a vertex does not see its own triangles). [0, 0.01].
  double visibility_offset = 1e-4;
  // When false, the nearest bone by distance is used without the visibility test (only for
  // comparisons: the paper's result needs it).
  bool test_visibility = true;
  // |cot| clamp for near-degenerate angles; edge weights below 0 (non-Delaunay edges) are set
  // to 0 so the weights obey the maximum principle. > 0.
  double max_cotangent = 1e3;
  // Joints (exact names) that own no bone, e.g. {"LHipJoint", "RHipJoint"}.
  std::vector<std::string> excluded_joints;

  // Throws InputError naming the field, its value and the rule.
  void Check() const;
};

struct BoneHeatSummary {
  int num_vertices = 0;
  int num_welded_vertices = 0;
  int num_faces = 0;
  int num_degenerate_faces = 0;     // zero area or repeated welded vertex: left out
  int num_isolated_vertices = 0;    // welded vertices in no face: weights = p directly
  int num_segments = 0;             // bone segments (a joint may own several)
  int num_bones = 0;                // joints that own at least one segment (one solve each)
  int num_no_visible_bone = 0;      // vertices that fell back to the nearest bone by distance
  int num_tied_vertices = 0;        // vertices whose p is shared by several bones
  int num_clamped_edges = 0;        // edges whose negative cotangent weight was set to 0
  double visibility_ms = 0;         // nearest visible bone (Embree)
  double factorization_ms = 0;      // Laplacian assembly + sparse LDLT
  double solve_ms = 0;              // one solve per bone
  double total_ms = 0;

  std::string ToString() const;
};

// One bone segment at rest, in world space.
struct HeatBoneSegment {
  int joint = -1;
  Vec3d head_in_world = Vec3d::Zero();
  Vec3d tail_in_world = Vec3d::Zero();
};

// The segments the joints own under the conventions above. `joint_tails_in_world` is empty or has
// one entry per joint (NaN = no tail). Throws InputError on a wrong size or an unknown excluded
// joint name.
std::vector<HeatBoneSegment> HeatBoneSegments(const BoneHeatOptions& options,
                                              const Skeleton& skeleton,
                                              const std::vector<Vec3d>& joint_tails_in_world);

// Bone-heat weights for every vertex of `rest_mesh` (its rest pose must match the skeleton's),
// at most kMaxInfluences per vertex, summing to 1. `summary` may be null. Throws InputError on
// a mesh without vertices or faces, non-finite positions, or a skeleton that owns no bone.
SkinWeights ComputeBoneHeatWeights(const BoneHeatOptions& options, const Mesh& rest_mesh,
                                   const Skeleton& skeleton,
                                   const std::vector<Vec3d>& joint_tails_in_world,
                                   BoneHeatSummary* summary = nullptr);

}  // namespace vbc
