#include "vbc/database/blobs.h"

#include <bit>
#include <cstring>

#include "vbc/util/exception.h"

namespace vbc {

static_assert(std::endian::native == std::endian::little,
              "catalog blobs are little-endian; add byte swapping for this platform");

namespace {

template <typename T>
void Append(std::string* out, const T* values, size_t count) {
  out->append(reinterpret_cast<const char*>(values), count * sizeof(T));
}

template <typename T>
T ReadAt(std::string_view blob, size_t index) {
  T value;
  std::memcpy(&value, blob.data() + index * sizeof(T), sizeof(T));
  return value;
}

}  // namespace

void CheckBlobSize(std::string_view blob, size_t expected, const std::string& where,
                   const char* what) {
  if (blob.size() != expected) {
    throw InputError("", where,
                     fmt::format("{} blob has {} bytes, expected {}", what, blob.size(), expected));
  }
}

std::string EncodeJoints(const JointArrayF& joints) {
  std::string out;
  out.reserve(kJointsBlobBytes);
  for (const Vec3f& p : joints) Append(&out, p.data(), 3);
  return out;
}

std::string EncodeCenter(const Vec3f& center) {
  std::string out;
  Append(&out, center.data(), 3);
  return out;
}

std::string EncodePose(const Pose& pose) {
  std::string out;
  out.reserve(PoseBlobBytes(static_cast<int>(pose.rotations.size())));
  Append(&out, pose.root_translation.data(), 3);
  for (const Quatd& q : pose.rotations) {
    const double wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
    Append(&out, wxyz, 4);
  }
  return out;
}

std::string EncodeVisibility(const FacetBitset& visible) {
  std::string out;
  Append(&out, visible.words.data(), visible.words.size());
  return out;
}

JointArrayF DecodeJoints(std::string_view blob, const std::string& where) {
  CheckBlobSize(blob, kJointsBlobBytes, where, "joints");
  JointArrayF joints;
  for (int j = 0; j < kNumCanonicalJoints; ++j) {
    for (int k = 0; k < 3; ++k) joints[j][k] = ReadAt<float>(blob, 3 * j + k);
  }
  return joints;
}

Vec3f DecodeCenter(std::string_view blob, const std::string& where) {
  CheckBlobSize(blob, kCenterBlobBytes, where, "camera centre");
  return Vec3f(ReadAt<float>(blob, 0), ReadAt<float>(blob, 1), ReadAt<float>(blob, 2));
}

Pose DecodePose(std::string_view blob, int num_joints, const std::string& where) {
  CheckBlobSize(blob, PoseBlobBytes(num_joints), where, "pose");
  Pose pose;
  pose.root_translation =
      Vec3d(ReadAt<double>(blob, 0), ReadAt<double>(blob, 1), ReadAt<double>(blob, 2));
  pose.rotations.resize(num_joints);
  for (int j = 0; j < num_joints; ++j) {
    const size_t at = 3 + 4 * size_t(j);
    pose.rotations[j] = Quatd(ReadAt<double>(blob, at), ReadAt<double>(blob, at + 1),
                              ReadAt<double>(blob, at + 2), ReadAt<double>(blob, at + 3));
  }
  return pose;
}

FacetBitset DecodeVisibility(std::string_view blob, int num_facets, const std::string& where) {
  CheckBlobSize(blob, VisibilityBlobBytes(num_facets), where, "visibility");
  FacetBitset visible(num_facets);
  if (!blob.empty()) std::memcpy(visible.words.data(), blob.data(), blob.size());
  // Bits past num_facets must be zero (FacetBitset's invariant).
  if (num_facets % 64 != 0 &&
      (visible.words.back() >> (num_facets % 64)) != 0) {
    throw InputError("", where, fmt::format("visibility blob has bits set past facet {}",
                                            num_facets - 1));
  }
  return visible;
}

}  // namespace vbc
