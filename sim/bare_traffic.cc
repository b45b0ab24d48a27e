#include "sim/bare_traffic.h"

#include <ctime>

#include <libsumo/libsumo.h>

namespace autocast::sim {
namespace {

// CPU time of this process: far less sensitive than wall time to other load on a shared machine.
double now_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

template <class PerStep>
Expected<SteppingStats> run_bare(const SumoOptions& o, int steps, PerStep per_step) {
  // Start through our bridge so both runs get identical SUMO arguments, then step with raw calls.
  auto traffic = SumoTraffic::start(o);
  if (!traffic) return traffic.error();
  SteppingStats s;
  try {
    const double t0 = now_s();
    for (int i = 0; i < steps; ++i) {
      libsumo::Simulation::step();
      s.vehicle_steps += per_step();
    }
    s.wall_s = now_s() - t0;
  } catch (const std::exception& e) {
    return Error{std::string("SUMO: ") + e.what()};
  }
  s.steps = steps;
  return s;
}

}  // namespace

Expected<SteppingStats> bare_stepping(const SumoOptions& o, int steps) {
  return run_bare(o, steps, [] { return static_cast<long long>(libsumo::Vehicle::getIDCount()); });
}

Expected<SteppingStats> bare_stepping_with_getters(const SumoOptions& o, int steps) {
  return run_bare(o, steps, [] {
    double sink = 0;
    const auto ids = libsumo::Vehicle::getIDList();
    for (const auto& id : ids) {
      const auto p = libsumo::Vehicle::getPosition3D(id);
      sink += p.x + libsumo::Vehicle::getAngle(id) + libsumo::Vehicle::getSpeed(id);
      sink += static_cast<double>(libsumo::Vehicle::getLaneID(id).size() + libsumo::Vehicle::getTypeID(id).size());
    }
    return static_cast<long long>(ids.size()) + (sink == -1.0 ? 1 : 0);  // keeps `sink` observable
  });
}

}  // namespace autocast::sim
namespace autocast::sim {

Expected<SteppingStats> bridge_stepping(const SumoOptions& o, int steps) {
  auto traffic = SumoTraffic::start(o);
  if (!traffic) return traffic.error();
  SteppingStats s;
  const double t0 = now_s();
  for (int i = 0; i < steps; ++i) {
    if (auto st = (*traffic)->step(); !st) return st.error();
    s.vehicle_steps += (*traffic)->vehicle_count();
  }
  s.wall_s = now_s() - t0;
  s.steps = steps;
  return s;
}

}  // namespace autocast::sim
