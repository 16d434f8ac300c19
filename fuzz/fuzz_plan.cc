#include "fuzz/fuzz_entries.h"

#include "vbc/retrieval/plan_io.h"
#include "fuzz/fuzz_common.h"

namespace vbc::fuzz {

namespace fs = std::filesystem;

void Plan(const uint8_t* data, size_t size) {
  const fs::path path = WriteInput("plan.json", data, size);
  Expect([&] { ReadPlanJson(path); });
}

}  // namespace vbc::fuzz
