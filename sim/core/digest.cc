#include "sim/core/digest.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "sim/core/rng.h"

namespace autocast {

std::string digest_hex(std::string_view text, std::string_view salt) {
  std::string salted(salt);
  salted += text;
  char hex[33];
  std::snprintf(hex, sizeof hex, "%016llx%016llx", static_cast<unsigned long long>(fnv1a64(text)),
                static_cast<unsigned long long>(fnv1a64(salted)));
  return hex;
}

Expected<InputFile> digest_file(std::string role, const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot read the " + role + " file: " + std::strerror(errno)};
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) return Error{path.string() + ": cannot read the " + role + " file"};
  std::error_code ec;
  const std::filesystem::path abs = std::filesystem::absolute(path, ec).lexically_normal();
  return InputFile{std::move(role), (ec ? path : abs).string(), digest_hex(bytes.str(), "autocast-file\n")};
}

}  // namespace autocast
