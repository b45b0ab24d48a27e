// Bookkeeping of the environmental awareness ratio (results/env_awareness.h) at each decision
// interval: what every present equipped vehicle knows of the vehicles around it, by ground truth.
#include <set>

#include "sim/cooperation_impl.h"

namespace autocast::sim {

void Cooperation::Impl::observe_environment(const WorldSnapshot& world, Time now) {
  std::vector<results::PlacedVehicle> everyone;
  everyone.reserve(world.vehicles.size());
  for (const VehicleState& v : world.vehicles) everyone.push_back({v.id.value, v.pose.x_m, v.pose.y_m});
  for (FleetVehicle& v : fleet.vehicles()) {
    if (!v.present) continue;
    // Received objects expire as they do at the ego's fusion (fusion.inbox_lifetime_s).
    std::erase_if(v.inbox, [&](const auto& kv) { return now - kv.second.capture_time > config.cooperation.inbox_lifetime; });
    std::set<int> own, received;
    for (const auto& t : v.tracks)
      if (t.truth_vehicle.valid()) own.insert(t.truth_vehicle.value);
    // A received object stands for the vehicle its sender's current track of it is (as fusion labels it).
    for (const auto& [key, obj] : v.inbox)
      for (const auto& src : fleet[SensorSlot{key.first}].tracks)
        if (src.id == obj.source_id && src.truth_vehicle.valid()) received.insert(src.truth_vehicle.value);
    // So does each equipped vehicle whose control message (its trajectory, the AutoCast counterpart
    // of a CAM) it heard within the same lifetime: cooperative awareness counts as received.
    for (std::size_t j = 0; j < v.heard.size(); ++j) {
      const auto& h = v.heard[j];
      const FleetVehicle& sender = fleet.vehicles()[j];
      if (h && sender.present && !h->waypoints.empty() && now - h->waypoints.front().time <= config.cooperation.inbox_lifetime)
        received.insert(sender.id.value);
    }
    env_awareness.observe({v.id.value, v.state.pose.x_m, v.state.pose.y_m}, everyone, own, received);
  }
}

}  // namespace autocast::sim
