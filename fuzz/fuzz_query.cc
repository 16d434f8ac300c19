#include "fuzz/fuzz_entries.h"

#include "vbc/query/query.h"
#include "fuzz/fuzz_common.h"

namespace vbc::fuzz {

namespace fs = std::filesystem;

void Query(const uint8_t* data, size_t size) {
  const fs::path path = WriteInput("query.json", data, size);
  Expect([&] { ReadQuery(path); });
}

}  // namespace vbc::fuzz
