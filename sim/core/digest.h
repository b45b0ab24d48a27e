// Content digests: the identity of a run's configuration and of the files it read. Not a
// cryptographic hash (collisions are unlikely, not hard to make), which is enough to tell two inputs
// apart; stable across platforms and builds.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "sim/core/status.h"

namespace autocast {

// 128 bits as 32 hex digits: FNV-1a 64 of the text and of the salted text.
std::string digest_hex(std::string_view text, std::string_view salt = "autocast-run\n");

// A file a run reads and a digest of its content. A run id covers every input's digest, so two
// configurations with the same file names but other contents are two runs, and the same files in
// another folder are one run.
struct InputFile {
  std::string role;    // what the run read it as: "scenario", "nod", "edg", "sumocfg", "net", "route", ...
  std::string path;    // absolute, as read (informative: the id covers only role and digest)
  std::string digest;  // digest_hex of the bytes
  bool operator==(const InputFile&) const = default;
};

// Reads and digests a file; Error naming it when it cannot be read.
Expected<InputFile> digest_file(std::string role, const std::filesystem::path& path);

}  // namespace autocast
