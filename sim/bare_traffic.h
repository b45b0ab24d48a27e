// Baselines for the traffic benchmark: the same SUMO configuration stepped with bare libsumo calls,
// so tools/bench/traffic can report what our bridge costs on top. libsumo stays inside sim/.
#pragma once

#include "sim/core/status.h"
#include "sim/sumo_traffic.h"

namespace autocast::sim {

struct SteppingStats {
  int steps = 0;
  long long vehicle_steps = 0;  // sum over steps of vehicles in the network
  double wall_s = 0.0;          // process CPU seconds spent stepping (not wall-clock)
};

// Simulation::step() alone, `steps` times.
Expected<SteppingStats> bare_stepping(const SumoOptions& options, int steps);
// Simulation::step() plus a getter per vehicle and variable (position, angle, speed, lane, type):
// what reading the world costs without subscriptions.
Expected<SteppingStats> bare_stepping_with_getters(const SumoOptions& options, int steps);
// Our bridge: SumoTraffic::step(), which reads every vehicle into a WorldSnapshot.
Expected<SteppingStats> bridge_stepping(const SumoOptions& options, int steps);

}  // namespace autocast::sim
