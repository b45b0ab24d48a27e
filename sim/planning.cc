#include "sim/planning.h"

namespace autocast::sim {

namespace {

// The plausibility check over the received objects: their verdicts into `in`, the rejected ones out
// of `received` and `sender`.
void check(const FleetVehicle& self, std::vector<perception::SharedObject>& received, std::vector<SensorSlot>& sender,
           Time now, const perception::PlausibilityConfig& config, PlannerInput& in) {
  std::vector<perception::ReceivedClaim> claims;
  std::vector<std::size_t> of;  // claim -> index into received
  for (std::size_t r = 0; r < received.size(); ++r) {
    const perception::SharedObject& s = received[r];
    perception::ReceivedClaim c;
    c.track.points_world = perception::transform_points(s.points_sender, s.sender_pose, Eigen::Isometry3d::Identity());
    if (c.track.points_world.empty()) continue;  // fusion skips it too
    c.track.box = perception::fit_box(c.track.points_world);
    c.track.sender = s.sender;
    c.track.last_update = s.capture_time;
    c.track.velocity_mps = s.velocity_mps;
    c.sender_sensor = s.sender_pose.translation();
    claims.push_back(std::move(c));
    of.push_back(r);
  }
  const std::vector<perception::Verdict> verdicts =
      perception::check_plausibility(self.tracks, self.state, self.sensor_pose.translation(), claims, now, config, &self.cloud);
  std::vector<bool> keep(received.size(), true);
  for (std::size_t c = 0; c < claims.size(); ++c) {
    const perception::SharedObject& s = received[of[c]];
    in.checked.push_back({s.sender, s.source_id, verdicts[c]});
    keep[of[c]] = !perception::rejected(verdicts[c]);
  }
  std::size_t w = 0;
  for (std::size_t r = 0; r < received.size(); ++r)
    if (keep[r]) {
      if (w != r) {
        received[w] = std::move(received[r]);
        sender[w] = sender[r];
      }
      ++w;
    }
  received.resize(w);
  sender.resize(w);
}

}  // namespace

PlannerInput fused_input(FleetVehicle& self, const Fleet& fleet, Time now, Time lifetime,
                         const perception::FusionConfig& fusion, const perception::PlausibilityConfig* defense) {
  std::erase_if(self.inbox, [&](const auto& kv) { return now - kv.second.capture_time > lifetime; });
  std::vector<perception::SharedObject> received;
  std::vector<SensorSlot> sender;
  for (const auto& [key, obj] : self.inbox) {
    received.push_back(obj);
    sender.push_back(SensorSlot{key.first});
  }
  PlannerInput in;
  if (defense) check(self, received, sender, now, *defense, in);
  perception::FusedView fused = perception::fuse(self.tracks, received, self.sensor_pose, now, nullptr, fusion);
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

PlannerInput own_input(const FleetVehicle& self) { return PlannerInput{self.tracks, 0, 0.0, {}}; }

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
