#include "sim/cp_figures.h"

#include <set>

#include "radio_models/data_plane_mac.h"
#include "sim/core/check.h"

namespace autocast::sim {

CpFigures::CpFigures(const scenarios::RunConfig& c)
    : interval_(c.run.decision_interval), env_(c.equip.awareness_radius_m), cp_(metrics_config(c)) {}

CpMetricsConfig CpFigures::metrics_config(const scenarios::RunConfig& c) {
  CpMetricsConfig m;
  m.ttc_conflict_s = c.outcome.ttc_s;
  m.pet_conflict_s = c.outcome.pet_s;
  m.near_miss_m = c.outcome.near_miss_m;
  // The MAC's own busy threshold (radio_models/data_plane_mac.cc gives each MAC's source).
  const auto mac = radio::find_mac(c.radio.mac);
  AC_CHECK_MSG(mac.ok(), mac.ok() ? "" : mac.error().message);  // the schema accepts registered names only
  m.cbr_threshold_dbm = (*mac)->cbr_threshold_dbm;
  return m;
}

void CpFigures::observe_channel(const Fleet& fleet, const radio::Medium& medium, const std::vector<radio::TxRecord>& on_air,
                                const DomainProblem& dp, long long objects_sent, const std::vector<Reception>& receptions) {
  cp_.add_sent(objects_sent);
  // The domain's vehicles are on its channel; others (another RSU's domain) hear none of it.
  std::set<int> members;
  for (SensorSlot s : dp.domain) members.insert(fleet.node_of(s).value);
  for (const radio::TxRecord& tx : on_air)
    for (int rx : members)
      if (rx != tx.req.sender && medium.rx_power_dbm(tx.req.sender, rx, tx.req.tx_power_dbm) >= cp_.config().cbr_threshold_dbm)
        cp_.add_busy(rx, tx.req.start, tx.end());
  for (const Reception& r : receptions)
    if (members.contains(r.receiver_node)) cp_.add_reception(r.distance_m, r.delivered);  // members are vehicles
}

void CpFigures::observe_environment(const Fleet& fleet, const WorldSnapshot& world, Time lifetime) {
  const Time now = world.time;
  std::vector<results::PlacedVehicle> everyone;
  everyone.reserve(world.vehicles.size());
  for (const VehicleState& v : world.vehicles) everyone.push_back({v.id.value, v.pose.x_m, v.pose.y_m});
  for (const FleetVehicle& v : fleet.vehicles()) {
    if (!v.present) continue;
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
      if (h && sender.present && !h->waypoints.empty() && now - h->waypoints.front().time <= lifetime) received.insert(sender.id.value);
    }
    env_.observe({v.id.value, v.state.pose.x_m, v.state.pose.y_m}, everyone, own, received);
  }
}

void CpFigures::observe_interval(const Fleet& fleet, const WorldSnapshot& world, Time lifetime) {
  observe_environment(fleet, world, lifetime);
  std::vector<int> present;
  std::vector<std::pair<int, results::MovingBox>> boxes;
  for (std::size_t k = 0; k < fleet.size(); ++k) {
    const FleetVehicle& v = fleet.vehicles()[k];
    if (!v.present) continue;
    present.push_back(fleet.node_of(SensorSlot{static_cast<int>(k)}).value);
    if (const VehicleState* s = world.find(v.id)) boxes.emplace_back(v.id.value, results::moving_box(*s));
  }
  cp_.end_interval(present, interval_, world.time, env_.totals());
  cp_.observe_pairs(boxes, world.time);
}

void CpFigures::fill(results::RunResult& r) const {
  r.awareness_ratio = env_.result();
  if (r.awareness_ratio) r.collective_perception = cp_.result();  // the same runs: equipped vehicles were sampled
}

}  // namespace autocast::sim
