// Helpers shared by the CLI commands: turn an Error into one line on stderr and an exit code.
#pragma once

#include <cstdio>

#include <CLI/CLI.hpp>

#include "sim/core/status.h"

namespace autocast::tools {

// Exit codes: 2 = bad input (the default), 1 = a run or a check failed.
[[noreturn]] inline void fail(const Error& e, int code = 2) {
  std::fprintf(stderr, "autocast: %s\n", e.message.c_str());
  throw CLI::RuntimeError(code);
}

}  // namespace autocast::tools
