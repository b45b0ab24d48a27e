// Helpers shared by the CLI commands: turn an error into one line on stderr and an exit code.
#pragma once

#include <string_view>
#include <utility>

#include "sim/core/status.h"

namespace autocast::tools {

// Prints "autocast <command>: <message>" ("autocast: <message>" when command is empty) to stderr and
// ends the command with exit code `code` (main turns the exception into the process exit code).
// Exit codes: 2 = bad input (the default), 1 = a run or a check failed.
[[noreturn]] void fail(std::string_view command, std::string_view message, int code = 2);
[[noreturn]] void fail(std::string_view command, const Error& e, int code = 2);
[[noreturn]] void fail(const Error& e, int code = 2);  // "autocast: <message>"

// The value of `e`, or fail(e.error(), code).
template <class T>
T take(Expected<T> e, int code = 2) {
  if (!e.ok()) fail(e.error(), code);
  return std::move(e).value();
}

}  // namespace autocast::tools
