#include "sim/planning.h"

namespace autocast::sim {

PlannerInput fused_input(FleetVehicle& self, const Fleet& fleet, Time now, Time lifetime,
                         const perception::FusionConfig& fusion) {
  std::erase_if(self.inbox, [&](const auto& kv) { return now - kv.second.capture_time > lifetime; });
  std::vector<perception::SharedObject> received;
  std::vector<SensorSlot> sender;
  for (const auto& [key, obj] : self.inbox) {
    received.push_back(obj);
    sender.push_back(SensorSlot{key.first});
  }
  perception::FusedView fused = perception::fuse(self.tracks, received, self.sensor_pose, now, nullptr, fusion);
  PlannerInput in;
  in.tracks = std::move(fused.tracks);
  for (std::size_t t = 0; t < in.tracks.size(); ++t) {
    const int r = fused.source[t];
    if (r < 0) continue;
    perception::Track& track = in.tracks[t];
    for (const auto& src : fleet[sender[static_cast<std::size_t>(r)]].tracks)
      if (src.id == received[static_cast<std::size_t>(r)].source_id) track.truth_vehicle = src.truth_vehicle;
    ++in.shared;
    in.staleness_ms_sum += track.age.seconds() * 1e3;
  }
  return in;
}

PlannerInput own_input(const FleetVehicle& self) { return PlannerInput{self.tracks, 0, 0.0}; }

ColliderSeen collider_seen(const PlannerInput& input, VehicleId collider) {
  ColliderSeen seen;
  if (!collider.valid()) return seen;
  for (const auto& t : input.tracks) {
    if (t.truth_vehicle != collider) continue;
    (t.shared ? seen.shared : seen.own) = true;
  }
  return seen;
}

}  // namespace autocast::sim
