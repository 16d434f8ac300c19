#include "fuzz/fuzz_entries.h"

namespace vbc::fuzz {

const std::vector<NamedEntry>& Entries() {
  static const std::vector<NamedEntry> entries = {
      {"bvh", &Bvh},           {"actor_glb", &ActorGlb},   {"cameras_json", &CamerasJson},
      {"cameras_easymocap", &CamerasEasyMocap}, {"cameras_qualisys", &CamerasQualisys},
      {"query", &Query},       {"plan", &Plan},            {"blobs", &Blobs},
  };
  return entries;
}

}  // namespace vbc::fuzz
