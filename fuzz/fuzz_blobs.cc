#include "fuzz/fuzz_entries.h"

#include "vbc/database/blobs.h"
#include "fuzz/fuzz_common.h"

namespace vbc::fuzz {

void Blobs(const uint8_t* data, size_t size) {
  // The first byte picks the pose's joint count and the visibility's facet count; the rest is cut
  // into the four blobs at fixed proportions, so every length is reached.
  if (size == 0) return;
  const int num_joints = data[0] % 40;
  const int num_facets = data[0] * 7;
  const std::string_view rest(reinterpret_cast<const char*>(data + 1), size - 1);
  const size_t q = rest.size() / 4;
  Expect([&] { DecodeJoints(rest.substr(0, q), "joints"); });
  Expect([&] { DecodeCenter(rest.substr(q, q), "center"); });
  Expect([&] { DecodePose(rest.substr(2 * q, q), num_joints, "pose"); });
  Expect([&] { DecodeVisibility(rest.substr(3 * q), num_facets, "visibility"); });
}

}  // namespace vbc::fuzz
