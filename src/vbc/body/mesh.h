// Triangle mesh with UVs and normals.
//
// Vertices may be split at UV seams (same position, different UV). `weld` maps every vertex to
// its welded position index, so geometry processing (Laplacians, bone heat) sees one closed
// surface while texturing keeps its seams.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "vbc/geometry/types.h"

namespace vbc {

struct Material {
  std::string name;
  cv::Mat texture;              // BGR 8-bit, may be empty (then base_color is used)
  Vec3f base_color = Vec3f(0.8f, 0.8f, 0.8f);  // linear-ish RGB in [0, 1]
};

struct Mesh {
  std::vector<Vec3f> positions;  // metres
  std::vector<Vec3f> normals;    // unit, per vertex
  std::vector<Vec2f> uvs;        // [0,1]^2, v down (glTF / image convention)
  std::vector<Vec3i> faces;      // counter-clockwise seen from outside
  std::vector<int> face_materials;  // per face index into materials (may be empty: all 0)
  std::vector<int> weld;         // per vertex: welded position id in [0, num_welded)
  std::vector<Material> materials;

  int num_vertices() const { return static_cast<int>(positions.size()); }
  int num_faces() const { return static_cast<int>(faces.size()); }
  int num_welded() const;
  // Checks sizes and index ranges; throws LogicError naming the broken array.
  void Validate() const;
};

// Area-weighted smooth vertex normals, shared across welded copies of a position.
std::vector<Vec3f> ComputeVertexNormals(const std::vector<Vec3f>& positions,
                                        const std::vector<Vec3i>& faces,
                                        const std::vector<int>& weld);

// Welds vertices whose positions are within `tolerance` metres; returns the weld map.
std::vector<int> WeldByPosition(const std::vector<Vec3f>& positions, float tolerance = 1e-6f);

AlignedBox3 BoundingBox(const std::vector<Vec3f>& positions);

// Per face, 1 where the face belongs to a closed, consistently oriented surface: a connected
// component (over welded vertices) in which every directed edge occurs once and its reverse once.
// Seen from outside, the nearest hit on such a surface always faces the camera, so its back faces
// can be culled without changing the image (eyes, loose cloth and other open parts cannot).
// Faces with a repeated welded vertex (degenerate) count as their component's, which they leave
// closed or open as its other faces do.
std::vector<uint8_t> ClosedSurfaceFaces(const Mesh& mesh);

}  // namespace vbc
