// Binary columns of the catalog. Every blob is a little-endian array with no header; its size is
// fixed by the schema (catalog.h) and checked on reading.
//   joints            16 x 3 float32: canonical joint positions (world or registered), metres
//   camera centre     3 float32, metres
//   pose              float64: root translation (3), then per skeleton joint a quaternion w x y z
//   visibility        ceil(num_facets / 64) uint64 words of a FacetBitset
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "vbc/body/body_parts.h"
#include "vbc/body/skeleton.h"
#include "vbc/geometry/types.h"
#include "vbc/raster/visibility.h"

namespace vbc {

using JointArrayF = std::array<Vec3f, kNumCanonicalJoints>;

inline constexpr size_t kJointsBlobBytes = kNumCanonicalJoints * 3 * sizeof(float);
inline constexpr size_t kCenterBlobBytes = 3 * sizeof(float);
inline size_t PoseBlobBytes(int num_joints) { return (3 + 4 * size_t(num_joints)) * sizeof(double); }
inline size_t VisibilityBlobBytes(int num_facets) { return size_t((num_facets + 63) / 64) * 8; }

std::string EncodeJoints(const JointArrayF& joints);
std::string EncodeCenter(const Vec3f& center);
std::string EncodePose(const Pose& pose);
std::string EncodeVisibility(const FacetBitset& visible);

// Decoders throw InputError naming `where` (the table row) when the size is wrong.
JointArrayF DecodeJoints(std::string_view blob, const std::string& where);
Vec3f DecodeCenter(std::string_view blob, const std::string& where);
Pose DecodePose(std::string_view blob, int num_joints, const std::string& where);
FacetBitset DecodeVisibility(std::string_view blob, int num_facets, const std::string& where);

// The decoders' checks without decoding (for the bulk loader).
void CheckBlobSize(std::string_view blob, size_t expected, const std::string& where,
                   const char* what);

}  // namespace vbc
