// Sweep benchmark: runs a sweep file through `autocast sweep --jobs N` into a fresh database and
// prints runs per minute, the sweep's CPU seconds (every worker's) and CPU per simulated second, and
// per scenario and mode the real-time factor (simulated seconds per wall second of one run). Then,
// unless --no-per-scenario, each scenario's runs of the same selection one after another in a child
// process of their own (one thread, as a sweep worker with 2 jobs on 2 cores): CPU per simulated
// second per scenario, which the machine's load does not distort as it does wall time.
// Target: the default 306-run sweep in under 10 minutes with 2 workers.
//   build/tools/bench/sweep [SWEEP.toml] [--jobs N] [--shard I/N] [--no-per-scenario]
// Default: scenarios/sweeps/nhtsa.toml --shard 0/6 (51 runs, every scenario and mode).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "results/store.h"
#include "scenarios/scenario.h"
#include "scenarios/sweep.h"
#include "sim/run.h"

namespace {

double cpu_s(const rusage& ru) {
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

// The runs one after another in a child process; false when one fails. sim_s and cpu_s are the
// child's simulated seconds and CPU seconds (user + system, from wait4).
bool run_in_child(const std::vector<autocast::scenarios::SweepRun>& runs, double& sim_s, double& cpu) {
  int fd[2];
  if (pipe(fd) != 0) return false;
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    close(fd[0]);
    double sim = 0;
    for (const auto& r : runs) {
      std::vector<std::string> a = r.assignments;
      a.insert(a.begin(), "threads=1");
      auto sc = autocast::scenarios::load_scenario(r.scenario, a);
      if (!sc) _exit(1);
      auto out = autocast::sim::run_scenario(*sc);
      if (!out) _exit(1);
      sim += out->record.sim_s;
    }
    if (write(fd[1], &sim, sizeof sim) != static_cast<ssize_t>(sizeof sim)) _exit(1);
    _exit(0);
  }
  close(fd[1]);
  const bool got = read(fd[0], &sim_s, sizeof sim_s) == static_cast<ssize_t>(sizeof sim_s);
  close(fd[0]);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  cpu = cpu_s(ru);
  return got && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string sweep = std::string(AUTOCAST_SOURCE_DIR) + "/scenarios/sweeps/nhtsa.toml";
  std::string jobs = "2", shard = "0/6";
  bool per_scenario = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--jobs" && i + 1 < argc) jobs = argv[++i];
    else if (a == "--shard" && i + 1 < argc) shard = argv[++i];
    else if (a == "--no-per-scenario") per_scenario = false;
    else sweep = a;
  }
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  const auto db = std::filesystem::temp_directory_path() / "autocast_bench_sweep.sqlite";
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(db.string() + ext);
  const std::string bin = (std::filesystem::path(argv[0]).parent_path() / ".." / "autocast").string();
  const std::string cmd = bin + " sweep " + sweep + " --jobs " + jobs + (shard == "all" ? "" : " --shard " + shard) +
                          " --db " + db.string() + " 2>/dev/null";
  rusage before{}, after{};
  getrusage(RUSAGE_CHILDREN, &before);
  const auto t0 = std::chrono::steady_clock::now();
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "sweep failed: %s\n", cmd.c_str());
    return 1;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  getrusage(RUSAGE_CHILDREN, &after);
  const double sweep_cpu = cpu_s(after) - cpu_s(before);
  auto store = autocast::results::Store::open(db.string(), autocast::results::Store::Mode::kExisting);
  if (!store) return std::fprintf(stderr, "%s\n", store.error().message.c_str()), 1;
  auto runs = store->list_runs();
  if (!runs) return 1;
  std::map<std::string, std::pair<double, double>> rtf;  // scenario/mode -> (sim, wall)
  double sim_total = 0;
  for (const auto& r : *runs) {
    auto& [sim, w] = rtf[r.scenario + " / " + r.mode];
    sim += r.sim_s;
    w += r.wall_s;
    sim_total += r.sim_s;
  }
  const double per_min = 60.0 * static_cast<double>(runs->size()) / wall;
  std::printf("%zu runs in %.1f s with %s workers: %.1f runs/min\n", runs->size(), wall, jobs.c_str(), per_min);
  std::printf("sweep CPU %.1f s (all workers): %.3f CPU s per simulated s\n", sweep_cpu, sim_total > 0 ? sweep_cpu / sim_total : 0.0);
  for (const auto& [k, v] : rtf) std::printf("  %-24s real-time factor %.2f (sim s per wall s of one run)\n", k.c_str(), v.first / v.second);
  std::printf("projected full 306-run sweep: %.1f min (target < 10)\n", 306.0 / per_min);
  if (!per_scenario) return 0;

  // The same selection again, scenario by scenario.
  auto spec = autocast::scenarios::load_sweep(sweep);
  if (!spec) return std::fprintf(stderr, "%s\n", spec.error().message.c_str()), 1;
  auto all = autocast::scenarios::expand_sweep(*spec);
  if (!all) return std::fprintf(stderr, "%s\n", all.error().message.c_str()), 1;
  std::vector<autocast::scenarios::SweepRun> selected = *all;
  if (shard != "all") {
    int i = 0, n = 1;
    if (auto st = autocast::scenarios::parse_shard(shard, i, n); !st) return std::fprintf(stderr, "%s\n", st.error().message.c_str()), 2;
    selected = autocast::scenarios::shard(*all, i, n);
  }
  std::map<std::string, std::vector<autocast::scenarios::SweepRun>> by_scenario;
  for (const auto& r : selected) by_scenario[r.scenario].push_back(r);
  double cpu_all = 0, sim_all = 0;
  for (const auto& [name, rs] : by_scenario) {
    double sim = 0, cpu = 0;
    if (!run_in_child(rs, sim, cpu)) return std::fprintf(stderr, "scenario %s: a run failed\n", name.c_str()), 1;
    cpu_all += cpu, sim_all += sim;
    std::printf("  %-24s %3zu runs, one after another: %.1f CPU s, %.3f CPU s per simulated s\n", name.c_str(), rs.size(), cpu,
                sim > 0 ? cpu / sim : 0.0);
  }
  std::printf("  %-24s %3zu runs: %.1f CPU s, %.3f CPU s per simulated s\n", "all", selected.size(), cpu_all,
              sim_all > 0 ? cpu_all / sim_all : 0.0);
  return 0;
}
