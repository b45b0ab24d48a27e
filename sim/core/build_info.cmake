# Writes the source of autocast::build_source() (sim/core/build_info.h) into OUTPUT, touching the
# file only when its content changes, so an unchanged commit relinks nothing. Run at build time:
#   cmake -DSOURCE_DIR=<repository root> -DOUTPUT=<file.cc> -P build_info.cmake
set(build "unknown")
find_program(AUTOCAST_GIT git)
if(AUTOCAST_GIT)
  execute_process(COMMAND "${AUTOCAST_GIT}" -C "${SOURCE_DIR}" rev-parse --show-toplevel
                  OUTPUT_VARIABLE top RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  # Only the source tree's own repository counts (a tarball unpacked inside another checkout is "unknown").
  if(rc EQUAL 0)
    file(REAL_PATH "${top}" top_real)
    file(REAL_PATH "${SOURCE_DIR}" source_real)
  endif()
  if(rc EQUAL 0 AND top_real STREQUAL source_real)
    execute_process(COMMAND "${AUTOCAST_GIT}" -C "${SOURCE_DIR}" rev-parse --verify HEAD
                    OUTPUT_VARIABLE head RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(rc EQUAL 0 AND head MATCHES "^[0-9a-f]+$")
      string(SUBSTRING "${head}" 0 12 build)
      # --no-optional-locks: never take the index lock (a concurrent git command must not fail).
      execute_process(COMMAND "${AUTOCAST_GIT}" --no-optional-locks -C "${SOURCE_DIR}" status --porcelain
                              --untracked-files=no
                      OUTPUT_VARIABLE changes RESULT_VARIABLE rc ERROR_QUIET)
      if(NOT rc EQUAL 0)
        set(build "unknown")
      elseif(NOT changes STREQUAL "")
        string(APPEND build "-dirty")
      endif()
    endif()
  endif()
endif()
file(CONFIGURE OUTPUT "${OUTPUT}" @ONLY CONTENT [[// Generated at build time by sim/core/build_info.cmake: do not edit.
#include "sim/core/build_info.h"

namespace autocast {

std::string build_source() { return "@build@"; }

}  // namespace autocast
]])
