// Traffic benchmark: one SUMO grid network with ~200 vehicles, stepped (1) with bare
// Simulation::step(), (2) bare step plus per-vehicle getters, (3) through our bridge
// (SumoTraffic::step, subscriptions into a WorldSnapshot). Prints vehicle-steps/s and the ratio of
// our bridge to bare stepping (target <= 1.3), from process CPU time. Each phase restarts SUMO
// with the same seed, so all three step the identical traffic.
//   build/tools/bench/traffic [--steps N] [--vehicles-per-s R]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "results/report.h"
#include "sim/bare_traffic.h"

namespace fs = std::filesystem;
using namespace autocast;

int main(int argc, char** argv) {
  int steps = 1500;             // 150 s at 0.1 s after the warm-up
  double period_s = 0.25;       // one new trip every 0.25 s: ~200 vehicles on the grid in steady state
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--steps") steps = std::atoi(argv[i + 1]);
    else if (a == "--trip-period-s") period_s = std::atof(argv[i + 1]);
  }
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  const fs::path dir = fs::temp_directory_path() / "autocast_bench_traffic";
  fs::create_directories(dir);
  const fs::path net = dir / "grid.net.xml", trips = dir / "trips.rou.xml";
  const auto python = results::find_python("");  // randomTrips.py needs only the standard library and sumolib
  if (!python) {
    std::fprintf(stderr, "traffic bench: %s\n", python.error().message.c_str());
    return 1;
  }
  const std::string gen = "netgenerate --grid --grid.number 6 --grid.length 150 --default.lanenumber 2 --no-turnarounds -o " +
                          net.string() + " > /dev/null 2>&1 && " + results::shell_quote(*python) +
                          " /usr/share/sumo/tools/randomTrips.py -n " + net.string() +
                          " -r " + trips.string() + " -o " + (dir / "trips.trips.xml").string() + " -e 400 -p " + std::to_string(period_s) +
                          " --seed 7 --fringe-factor 5 --min-distance 300 > /dev/null 2>&1";
  if (std::system(gen.c_str()) != 0) {
    std::fprintf(stderr, "traffic bench: netgenerate/randomTrips failed (packages sumo, sumo-tools)\n");
    return 1;
  }
  sim::SumoOptions o;
  o.net_file = net;
  o.step = Time::from_ms(100);
  o.seed = 7;
  o.extra_args = {"-r", trips.string(), "--time-to-teleport", "-1"};
  auto report = [](const char* name, const Expected<sim::SteppingStats>& s) {
    if (!s) {
      std::fprintf(stderr, "%s: %s\n", name, s.error().message.c_str());
      std::exit(1);
    }
    std::printf("%-28s %6d steps  %8.0f vehicles/step  %9.0f vehicle-steps/s  %7.3f CPU s\n", name, s->steps,
                static_cast<double>(s->vehicle_steps) / s->steps, s->vehicle_steps / s->wall_s, s->wall_s);
    return s->wall_s;
  };
  // Interleaved twice, best of two: load from other processes hits each variant alike.
  double bare = 1e300, getters = 1e300, ours = 1e300;
  for (int round = 0; round < 2; ++round) {
    bare = std::min(bare, report("bare Simulation::step", sim::bare_stepping(o, steps)));
    getters = std::min(getters, report("bare step + getters", sim::bare_stepping_with_getters(o, steps)));
    ours = std::min(ours, report("autocast SumoTraffic::step", sim::bridge_stepping(o, steps)));
  }
  std::printf("ratio ours / bare step          %.3f   (target <= 1.3)\n", ours / bare);
  std::printf("ratio ours / bare step+getters  %.3f\n", ours / getters);
  return 0;
}
