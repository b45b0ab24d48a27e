#include "sim/oracle.h"

#include "perception/fusion.h"

namespace autocast::sim {

void Oracle::deliver(Fleet& fleet, SensorSlot ego, Time now, const std::function<Trajectory(SensorSlot)>& route_of) const {
  if (!config_.every_vehicle) return deliver_to(fleet, ego, route_of(ego), now);
  for (std::size_t k = 0; k < fleet.size(); ++k) {
    const SensorSlot s{static_cast<int>(k)};
    if (fleet.vehicles()[k].present) deliver_to(fleet, s, route_of(s), now);
  }
}

void Oracle::deliver_to(Fleet& fleet, SensorSlot receiver, const Trajectory& route, Time now) const {
  FleetVehicle& ego = fleet[receiver];
  for (std::size_t i = 0; i < fleet.size(); ++i) {
    const FleetVehicle& v = fleet.vehicles()[i];
    if (SensorSlot{static_cast<int>(i)} == receiver || !v.present) continue;
    for (const auto& tr : v.tracks) {
      if (tr.truth_vehicle == ego.id) continue;
      if (!perception::relevance(route, ego.state.length_m, ego.state.width_m, tr, now, config_.relevance).can_collide) continue;
      ego.inbox[{static_cast<int>(i), tr.id.value}] = perception::make_shared(tr, v.id, v.sensor_pose, v.captured);
    }
  }
}

}  // namespace autocast::sim
