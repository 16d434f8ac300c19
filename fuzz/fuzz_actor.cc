#include "fuzz/fuzz_entries.h"

#include "vbc/actor/actor_gltf.h"
#include "fuzz/fuzz_common.h"

namespace vbc::fuzz {

namespace fs = std::filesystem;

void ActorGlb(const uint8_t* data, size_t size) {
  const fs::path path = WriteInput("fuzz.glb", data, size);
  Expect([&] { LoadActorGlb(path); });
}

}  // namespace vbc::fuzz
