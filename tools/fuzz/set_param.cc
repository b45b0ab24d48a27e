// Fuzzes the `--set key=value` parser: the input is one assignment per line, applied with
// Params::apply_assignment to a loaded built-in scenario (chosen by the first byte), then resolved
// into a RunConfig (Scenario::resolve -> resolve_config). The first line also goes to parse_shard
// (`--shard I/N`).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "scenarios/scenario.h"
#include "scenarios/sweep.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace autocast::scenarios;
  static const std::vector<Scenario> builtins = [] {
    std::vector<Scenario> out;
    for (const auto& name : builtin_scenarios()) {
      auto sc = load_scenario(name);
      AC_CHECK_MSG(sc.ok(), sc.error().message);
      out.push_back(*sc);
    }
    AC_CHECK(!out.empty());
    return out;
  }();
  if (size == 0) return 0;
  Scenario sc = builtins[data[0] % builtins.size()];
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::vector<std::string> lines;
  for (std::size_t begin = 0; begin <= text.size();) {
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    lines.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  int shard_i = 0, shard_n = 0;
  (void)parse_shard(lines.front(), shard_i, shard_n);
  for (const auto& line : lines)
    if (!sc.params.apply_assignment(line, "--set")) return 0;
  if (!sc.resolve("--set")) return 0;
  (void)sc.params.to_json();
  return 0;
}
