// Which source a binary was built from, recorded at build time (sim/core/build_info.cmake runs on
// every build and rewrites the generated source only when the answer changed).
#pragma once

#include <string>

namespace autocast {

// The git commit of the source tree as 12 lower-case hex digits, with "-dirty" appended when tracked
// files differed from it (untracked files do not count), e.g. "3f73eb4a1b2c" or "3f73eb4a1b2c-dirty";
// "unknown" when the source was not a git checkout (a tarball) or git was not available.
std::string build_source();

}  // namespace autocast
