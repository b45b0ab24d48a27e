// Sweep benchmark: runs a sweep file through `autocast sweep --jobs N` into a fresh database and
// prints runs per minute and, per scenario and mode, the real-time factor (simulated seconds per
// wall second of one run). Target: the default 306-run sweep in under 10 minutes with 2 workers.
//   build/tools/bench/sweep [SWEEP.toml] [--jobs N] [--shard I/N]
// Default: scenarios/sweeps/nhtsa.toml --shard 0/6 (51 runs, every scenario and mode).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "results/store.h"

int main(int argc, char** argv) {
  std::string sweep = std::string(AUTOCAST_SOURCE_DIR) + "/scenarios/sweeps/nhtsa.toml";
  std::string jobs = "2", shard = "0/6";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--jobs" && i + 1 < argc) jobs = argv[++i];
    else if (a == "--shard" && i + 1 < argc) shard = argv[++i];
    else sweep = a;
  }
  const auto db = std::filesystem::temp_directory_path() / "autocast_bench_sweep.sqlite";
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(db.string() + ext);
  const std::string bin = (std::filesystem::path(argv[0]).parent_path() / ".." / "autocast").string();
  const std::string cmd = bin + " sweep " + sweep + " --jobs " + jobs + (shard == "all" ? "" : " --shard " + shard) +
                          " --db " + db.string() + " 2>/dev/null";
  const auto t0 = std::chrono::steady_clock::now();
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "sweep failed: %s\n", cmd.c_str());
    return 1;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto store = autocast::results::Store::open(db.string(), autocast::results::Store::Mode::kExisting);
  if (!store) return std::fprintf(stderr, "%s\n", store.error().message.c_str()), 1;
  auto runs = store->list_runs();
  if (!runs) return 1;
  std::map<std::string, std::pair<double, double>> rtf;  // scenario/mode -> (sim, wall)
  for (const auto& r : *runs) {
    auto& [sim, w] = rtf[r.scenario + " / " + r.mode];
    sim += r.sim_s;
    w += r.wall_s;
  }
  const double per_min = 60.0 * static_cast<double>(runs->size()) / wall;
  std::printf("%zu runs in %.1f s with %s workers: %.1f runs/min\n", runs->size(), wall, jobs.c_str(), per_min);
  for (const auto& [k, v] : rtf) std::printf("  %-24s real-time factor %.2f (sim s per wall s of one run)\n", k.c_str(), v.first / v.second);
  std::printf("projected full 306-run sweep: %.1f min (target < 10)\n", 306.0 / per_min);
  return 0;
}
