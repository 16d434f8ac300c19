// What the harness entries (fuzz_entries.h) share: inputs written to files, and the rule that an
// InputError is the expected answer to bad input while anything else escapes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "vbc/util/exception.h"

namespace vbc::fuzz {

// This process's own scratch folder (TMPDIR/vbc_fuzz_<pid>), made on first use; whoever runs
// the entries in-process may remove it when done (fuzz_smoke_test does).
const std::filesystem::path& ScratchFolder();

// Writes the input to `name` in ScratchFolder() (the parsers read files).
std::filesystem::path WriteInput(const std::string& name, const uint8_t* data, size_t size);

inline std::string Text(const uint8_t* data, size_t size) {
  return size == 0 ? std::string() : std::string(reinterpret_cast<const char*>(data), size);
}

// Runs `read`; an InputError is the expected answer to bad input, anything else escapes.
template <typename Read>
void Expect(const Read& read) {
  try {
    read();
  } catch (const InputError&) {
  }
}

}  // namespace vbc::fuzz
