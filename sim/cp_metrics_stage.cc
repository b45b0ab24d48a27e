// Bookkeeping of the collective-perception figures (sim/cp_metrics.h): what the data plane put on
// air in each domain and who decoded it, and the equipped vehicles present at each decision interval.
#include <set>

#include "sim/cooperation_impl.h"

namespace autocast::sim {

CpMetricsConfig Cooperation::Impl::cp_metrics_config(const scenarios::RunConfig& c) {
  CpMetricsConfig m;
  m.ttc_conflict_s = c.outcome.ttc_s;
  m.pet_conflict_s = c.outcome.pet_s;
  m.near_miss_m = c.outcome.near_miss_m;
  // 802.11p counts the channel busy from its CCA threshold (-85 dBm, ETSI TS 102 687 uses the same
  // for its CBR); LTE-V2X from an S-RSSI of -94 dBm (ETSI TS 103 574, as our SPS MAC).
  m.cbr_threshold_dbm = c.radio.mac == radio::MacKind::kCsma ? -85.0 : -94.0;
  return m;
}

void Cooperation::Impl::observe_channel(const DomainProblem& dp, const std::vector<Packet>& packets,
                                        const std::vector<Reception>& receptions) {
  cp.add_sent(static_cast<long long>(packets.size()));
  // The domain's vehicles are on its channel; others (another RSU's domain) hear none of it.
  std::set<int> members;
  for (SensorSlot s : dp.domain) members.insert(fleet.node_of(s).value);
  for (const radio::TxRecord& tx : data_plane->last_on_air())
    for (int rx : members)
      if (rx != tx.req.sender && medium->rx_power_dbm(tx.req.sender, rx, tx.req.tx_power_dbm) >= cp.config().cbr_threshold_dbm)
        cp.add_busy(rx, tx.req.start, tx.end());
  for (const Reception& r : receptions)
    if (members.contains(r.receiver_node)) cp.add_reception(r.distance_m, r.delivered);  // members are vehicles
}

void Cooperation::Impl::observe_interval(const WorldSnapshot& world) {
  std::vector<int> present;
  std::vector<std::pair<int, results::MovingBox>> boxes;
  for (std::size_t k = 0; k < fleet.size(); ++k) {
    const FleetVehicle& v = fleet.vehicles()[k];
    if (!v.present) continue;
    present.push_back(fleet.node_of(SensorSlot{static_cast<int>(k)}).value);
    if (const VehicleState* s = world.find(v.id)) boxes.emplace_back(v.id.value, results::moving_box(*s));
  }
  cp.end_interval(present, config.run.decision_interval, world.time, env_awareness.totals());
  cp.observe_pairs(boxes, world.time);
}

}  // namespace autocast::sim
