// Scaling of the full AutoCast loop (issue 13): the `scale` scenario (a signalised junction, the
// left-turn actors and background_count SUMO-driven background vehicles, every one equipped: senses,
// shares, receives; RSU at the junction) with 10 .. 200 equipped vehicles. For each count it runs the
// loop with `--threads` worker threads and with 1, each in its own process (libsumo is one per
// process; the peak RSS is then the run's own), and prints one JSON line per count: the mean number of
// equipped vehicles present, wall and CPU ms per 100 ms decision interval (everything: traffic steps,
// frames, control and data planes, planning), realtime_factor = 100 / wall ms, peak RSS, and the same
// with threads=1 side by side. lidar_cpu_share is the share of the loop's CPU spent in LiDAR scans
// (ray set-up, Embree tracing, returns): the ray-tracing limit is reached as it nears 1.
// cpu_per_vehicle_vs_first is CPU per present vehicle against that of the first count, in the same
// invocation (threads=1, which the machine's load distorts least). The first --warmup_s seconds (the
// network filling) are not timed. Output is always JSON lines (--json is accepted for scripts).
//   build/tools/bench/scale [--counts 10,20,40,100,200] [--seconds 6] [--warmup_s 1] [--threads N]
//                           [--set key=value ...] [--json]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <thread>
#include <vector>

#include "sim/run.h"

using namespace autocast;

namespace {

struct Measured {
  double vehicles = 0, wall_ms = 0, cpu_ms = 0, rss_mb = 0, lidar_share = 0;
  int intervals = 0;
};

double cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
double wall_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// One run in this process; returns false (with a message on stderr) on an error.
bool measure(int count, int threads, double seconds, double warmup_s, const std::vector<std::string>& sets, Measured& m) {
  std::vector<std::string> a = {"background_count=" + std::to_string(std::max(1, count - 2)),  // + ego and collider
                                "threads=" + std::to_string(threads), "timeout_s=" + std::to_string(seconds + 1)};
  a.insert(a.end(), sets.begin(), sets.end());
  auto sc = scenarios::load_scenario("scale", a);
  if (!sc) return std::fprintf(stderr, "%s\n", sc.error().message.c_str()), false;
  auto run = sim::ScenarioRun::start(*sc);
  if (!run) return std::fprintf(stderr, "%s\n", run.error().message.c_str()), false;
  (*run)->measure_lidar_cpu();
  const Time end = Time::from_seconds(seconds), warm = Time::from_seconds(warmup_s);
  const Time interval = sc->config.run.decision_interval;
  double w0 = 0, c0 = 0, l0 = 0, present = 0;
  bool timing = false;
  while ((*run)->world().time < end) {  // on past the actors' finish: the background goes on
    if (!timing && (*run)->world().time >= warm) timing = true, w0 = wall_s(), c0 = cpu_s(), l0 = (*run)->lidar_cpu_s();
    if (auto st = (*run)->step(); !st) return std::fprintf(stderr, "%s\n", st.error().message.c_str()), false;
    const WorldSnapshot& w = (*run)->world();
    if (timing && w.time.ns % interval.ns == 0) {
      ++m.intervals;
      present += static_cast<double>(w.vehicles.size());
    }
  }
  const double wall = wall_s() - w0, cpu = cpu_s() - c0, lidar = (*run)->lidar_cpu_s() - l0;
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  m.vehicles = m.intervals ? present / m.intervals : 0;
  m.wall_ms = m.intervals ? 1e3 * wall / m.intervals : 0;
  m.cpu_ms = m.intervals ? 1e3 * cpu / m.intervals : 0;
  m.rss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;
  m.lidar_share = cpu > 0 ? lidar / cpu : 0;
  return true;
}

// measure() in a child process; the numbers come back through a pipe.
bool measure_in_child(int count, int threads, double seconds, double warmup_s, const std::vector<std::string>& sets,
                      Measured& m) {
  int fd[2];
  if (pipe(fd) != 0) return false;
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    close(fd[0]);
    Measured r;
    const bool ok = measure(count, threads, seconds, warmup_s, sets, r);
    if (ok && write(fd[1], &r, sizeof r) != static_cast<ssize_t>(sizeof r)) _exit(1);
    _exit(ok ? 0 : 1);
  }
  close(fd[1]);
  const bool got = read(fd[0], &m, sizeof m) == static_cast<ssize_t>(sizeof m);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return got && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> counts = {10, 20, 40, 100, 200};
  double seconds = 6.0, warmup_s = 1.0;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::string> sets;
  for (int i = 1; i < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--json") {  // the only output format
      --i;
      continue;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "option %s needs a value\n", k.c_str());
      return 2;
    }
    const std::string v = argv[i + 1];
    if (k == "--counts") {
      counts.clear();
      for (std::size_t p = 0; p < v.size();) {
        const std::size_t q = v.find(',', p);
        counts.push_back(std::atoi(v.substr(p, q - p).c_str()));
        p = q == std::string::npos ? v.size() : q + 1;
      }
    } else if (k == "--seconds") {
      seconds = std::atof(v.c_str());
    } else if (k == "--warmup_s") {
      warmup_s = std::atof(v.c_str());
    } else if (k == "--threads") {
      threads = std::atoi(v.c_str());
    } else if (k == "--set") {
      sets.push_back(v);
    } else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  double first_per_vehicle = 0;
  for (int n : counts) {
    Measured par, one;
    if (!measure_in_child(n, threads, seconds, warmup_s, sets, par) || !measure_in_child(n, 1, seconds, warmup_s, sets, one)) {
      std::fprintf(stderr, "scale: the run with %d vehicles failed\n", n);
      return 1;
    }
    const double per_vehicle = one.vehicles > 0 ? one.cpu_ms / one.vehicles : 0;
    if (first_per_vehicle == 0) first_per_vehicle = per_vehicle;
    std::printf("{\"vehicles\": %d, \"vehicles_present\": %.1f, \"intervals\": %d, \"threads\": %d, "
                "\"wall_ms_per_interval\": %.1f, \"cpu_ms_per_interval\": %.1f, \"realtime_factor\": %.3f, \"peak_rss_mb\": %.0f, "
                "\"lidar_cpu_share\": %.3f, "
                "\"threads_1\": {\"wall_ms_per_interval\": %.1f, \"cpu_ms_per_interval\": %.1f, \"realtime_factor\": %.3f, \"peak_rss_mb\": %.0f, "
                "\"lidar_cpu_share\": %.3f, \"cpu_ms_per_vehicle\": %.2f, \"cpu_per_vehicle_vs_first\": %.2f}, "
                "\"speedup\": %.2f}\n",
                n, par.vehicles, par.intervals, threads, par.wall_ms, par.cpu_ms, 100.0 / par.wall_ms, par.rss_mb, par.lidar_share,
                one.wall_ms, one.cpu_ms, 100.0 / one.wall_ms, one.rss_mb, one.lidar_share, per_vehicle,
                first_per_vehicle > 0 ? per_vehicle / first_per_vehicle : 0.0, one.wall_ms / par.wall_ms);
    std::fflush(stdout);
  }
  return 0;
}
