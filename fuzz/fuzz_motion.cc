#include "fuzz/fuzz_entries.h"

#include "vbc/motion/bvh_validate.h"
#include "vbc/motion/motion_import.h"
#include "fuzz/fuzz_common.h"

namespace vbc::fuzz {

namespace fs = std::filesystem;

void Bvh(const uint8_t* data, size_t size) {
  const std::string text = Text(data, size);
  bool valid = false;
  Expect([&] {
    ValidateBvh(text, "fuzz.bvh");
    valid = true;
  });
  if (!valid) return;
  const fs::path path = WriteInput("fuzz.bvh", data, size);
  Expect([&] { ImportMotion(MotionImportOptions{}, path); });
}

}  // namespace vbc::fuzz
