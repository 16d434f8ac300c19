#include "fuzz/fuzz_entries.h"

#include <cstdlib>

#include "vbc/retrieval/plan_io.h"
#include "vbc/retrieval/plan_view.h"
#include "fuzz/fuzz_common.h"

namespace vbc::fuzz {

namespace fs = std::filesystem;

void Plan(const uint8_t* data, size_t size) {
  const fs::path path = WriteInput("plan.json", data, size);
  Expect([&] {
    const vbc::Plan plan = ReadPlan(path);
    PlanText(plan, /*per_frame=*/true);
    // What was read is written back and read again unchanged.
    const Json json = PlanToJson(plan);
    if (PlanToJson(PlanFromJson(json, "plan written again")) != json) std::abort();
  });
}

}  // namespace vbc::fuzz
