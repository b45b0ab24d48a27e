// Cost of the AutoCast loop with background vehicles taking part: steps one scenario in mode
// autocast with the background stream on and prints the process CPU time of each decision-interval
// step (sense every vehicle, control plane, schedule, data plane, plan) against the number of
// background vehicles present, and the mean of the other traffic steps, until the run ends.
//   build/tools/bench/cooperation [--scenario left_turn] [--seconds 40] [--flow 5400] [--mac tdma]
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include "sim/run.h"

using namespace autocast;

int main(int argc, char** argv) {
  std::string scenario = "left_turn", mac = "tdma";
  double seconds = 40.0, flow = 5400.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--scenario") scenario = argv[i + 1];
    else if (a == "--seconds") seconds = std::atof(argv[i + 1]);
    else if (a == "--flow") flow = std::atof(argv[i + 1]);
    else if (a == "--mac") mac = argv[i + 1];
  }
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  auto sc = scenarios::load_scenario(scenario, {"mode=autocast", "background=true", "background_veh_per_h=" + std::to_string(flow),
                                                "radio.mac=" + mac, "timeout_s=" + std::to_string(seconds + 1)});
  if (!sc) {
    std::fprintf(stderr, "%s\n", sc.error().message.c_str());
    return 2;
  }
  auto run = sim::ScenarioRun::start(*sc);
  if (!run) {
    std::fprintf(stderr, "%s\n", run.error().message.c_str());
    return 1;
  }
  struct Acc { double ms = 0; int n = 0; };
  std::map<int, Acc> decision;  // by background vehicles present
  Acc other;
  const Time end = Time::from_seconds(seconds);
  while (!(*run)->finished() && (*run)->world().time < end) {
    const std::clock_t c0 = std::clock();
    if (auto st = (*run)->step(); !st) {
      std::fprintf(stderr, "%s\n", st.error().message.c_str());
      return 1;
    }
    const double ms = 1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    const WorldSnapshot& w = (*run)->world();
    int background = 0;
    for (const auto& v : w.vehicles) background += v.role == Role::kBackground;
    Acc& a = w.time.ns % Time::from_ms(100).ns == 0 ? decision[background] : other;
    a.ms += ms;
    ++a.n;
  }
  std::printf("%s, mac %s, flow %.0f veh/h: CPU ms per decision-interval step by background vehicles present\n",
              scenario.c_str(), mac.c_str(), flow);
  std::printf("%12s %10s %12s\n", "background", "intervals", "ms/interval");
  for (const auto& [n, a] : decision) std::printf("%12d %10d %12.1f\n", n, a.n, a.ms / a.n);
  std::printf("other traffic steps: %d, %.2f ms each\n", other.n, other.n ? other.ms / other.n : 0.0);
  return 0;
}
