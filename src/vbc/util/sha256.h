// SHA-256 (FIPS 180-4) of bytes and files, as lowercase hex: the same 64 digits `sha256sum`
// prints, so a user can check a digest vbc records by hand. For identifying content (the actor a
// database was made with), not for security.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace vbc {

std::string Sha256Hex(std::string_view bytes);
// The digest of a file's bytes (ReadFileToString: InputError naming the file when it cannot be
// read or is not a regular file).
std::string FileSha256Hex(const std::filesystem::path& path);

}  // namespace vbc
