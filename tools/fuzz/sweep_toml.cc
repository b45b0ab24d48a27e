// Fuzzes the sweep file loader: the input is a sweep file, loaded with scenarios::load_sweep and, when
// it expands to a few runs, expanded and validated (each run's scenario loaded with its --set list).
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "scenarios/sweep.h"
#include "tools/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace autocast::scenarios;
  static const autocast::fuzz::TempDir dir;
  const auto file = dir.path() / "sweep.toml";
  autocast::fuzz::write_file(file, data, size);
  auto spec = load_sweep(file.string());
  if (!spec) return 0;
  // Expansion loads one scenario per run: keep it to small sweeps so each input stays fast.
  std::size_t runs = spec->scenarios.size();
  for (const auto& a : spec->axes) runs = a.values.empty() ? 0 : std::min<std::size_t>(runs * a.values.size(), 1000);
  if (runs > 24) return 0;
  auto expanded = expand_sweep(*spec, {"timeout_s=10"});
  if (!expanded) return 0;
  (void)shard(*expanded, 0, 2);
  return 0;
}
