#include "tools/cli_util.h"

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

namespace autocast::tools {

void fail(std::string_view command, std::string_view message, int code) {
  const std::string prefix = command.empty() ? std::string("autocast") : "autocast " + std::string(command);
  std::fprintf(stderr, "%s: %.*s\n", prefix.c_str(), static_cast<int>(message.size()), message.data());
  std::fflush(stderr);
  throw CLI::RuntimeError(code);
}

void fail(std::string_view command, const Error& e, int code) { fail(command, e.message, code); }

void fail(const Error& e, int code) { fail(std::string_view(), e.message, code); }

}  // namespace autocast::tools
