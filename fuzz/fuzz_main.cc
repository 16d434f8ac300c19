// A libFuzzer harness: compiled once per entry of fuzz_entries.h, VBC_FUZZ_ENTRY naming it
// (fuzz/CMakeLists.txt). Built with -DVBC_FUZZ=ON by clang; run by scripts/fuzz.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_entries.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  vbc::fuzz::VBC_FUZZ_ENTRY(data, size);
  return 0;
}
