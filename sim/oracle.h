// Mode oracle, the upper bound of cooperation: at every decision interval each receiver gets, at once
// and without loss, every object that any other present vehicle tracks and that is relevant to it
// (perception::relevance against the receiver's own broadcast trajectory). The receivers: the ego of a
// built-in scenario; every equipped vehicle on a SUMO configuration. No state beyond its configuration:
// what it delivers lands in the receivers' inboxes, which fusion reads as in mode autocast.
#pragma once

#include <functional>

#include "perception/spatial.h"
#include "sim/core/trajectory.h"
#include "sim/fleet.h"

namespace autocast::sim {

struct OracleConfig {
  perception::RelevanceConfig relevance;
  bool every_vehicle = false;  // every present vehicle receives (a SUMO configuration), else the ego only
};

class Oracle {
 public:
  explicit Oracle(const OracleConfig& config = {}) : config_(config) {}
  // One decision interval: `route_of(slot)` is the trajectory that slot broadcasts now.
  void deliver(Fleet& fleet, SensorSlot ego, Time now, const std::function<Trajectory(SensorSlot)>& route_of) const;
  // Every object relevant to `receiver` (its trajectory `route`) from every other present vehicle.
  void deliver_to(Fleet& fleet, SensorSlot receiver, const Trajectory& route, Time now) const;

 private:
  OracleConfig config_;
};

}  // namespace autocast::sim
