#include "sim/distributed.h"

#include <algorithm>

#include "scheduler/problem.h"

namespace autocast::sim {

void DistributedRegions::forget(SensorSlot s) {
  for (auto& [id, r] : state_.heard) r.forget(s);
}

Status DistributedRegions::interval(Time now, const Fleet& fleet, const std::vector<ControlMessage>& messages,
                                    const std::vector<Eigen::Vector2d>& rsus, DomainScheduler& domains) {
  DistributedState& st = state_;
  const std::uint64_t interval = st.intervals++;
  std::vector<ClusterVehicle> present;
  for (std::size_t k = 0; k < fleet.size(); ++k)
    if (const FleetVehicle& v = fleet.vehicles()[k]; v.present) present.push_back({static_cast<int>(k), v.id, v.state.pose.position()});
  const ClusterStep step = update_clusters(st.clusters, present, rsus, config_.rsu_reach_m, config_.cluster, now);
  for (const Region& r : step.dissolved) {
    st.heard.erase(r.id);  // a new leader starts from what it hears itself
    st.log[static_cast<std::size_t>(r.id)].dissolved_s = now.seconds();
  }
  for (const Region& r : st.clusters.regions)
    if (std::find(step.elected.begin(), step.elected.end(), r.id) != step.elected.end()) {
      AC_CHECK(static_cast<std::size_t>(r.id) == st.log.size());  // ids count elections
      st.log.push_back({r.id, fleet[SensorSlot{r.leader}].name, r.center.x(), r.center.y(), r.cell, r.channel, now.seconds(), {}, 0, 0});
    }
  struct Planned {
    int region;
    PlannedDomain domain;
  };
  std::vector<Planned> planned;
  for (const Region& r : st.clusters.regions) {  // by id
    const SensorSlot leader{r.leader};
    const RadioNode node = fleet.node_of(leader);
    RsuState& heard = st.heard[r.id];
    hear_object_maps(heard, fleet, messages, leader, [&domains, node](SensorSlot s) { return domains.control_chance(s, node); }, rng_);
    std::vector<SensorSlot> members;
    for (const int s : step.members(r.id)) members.push_back(SensorSlot{s});
    AC_ASSIGN_OR_RETURN(auto frames, scheduler::make_frames(config_.rate_bps, config_.interval, config_.frames));
    DomainProblem dp = scheduling_problem(heard, fleet, std::move(members),
                                          [&domains](SensorSlot a, SensorSlot b) { return domains.chance(a, b); }, std::move(frames));
    const std::uint64_t seed =
        RngStream(config_.seed, "cluster_scheduler", interval * 1'000'003ULL + static_cast<std::uint64_t>(r.id)).next_u64();
    AC_ASSIGN_OR_RETURN(auto p, domains.plan_domain(now, std::move(dp), node, leader, seed, rng_));
    if (!p) continue;
    st.log[static_cast<std::size_t>(r.id)].scheduled += p->scheduled;
    planned.push_back({r.id, std::move(*p)});
  }
  for (const int channel : {0, 1}) {
    std::vector<const PlannedDomain*> batch;
    std::vector<int> of;
    for (const Planned& p : planned)
      if (st.log[static_cast<std::size_t>(p.region)].channel == channel) {
        batch.push_back(&p.domain);
        of.push_back(p.region);
      }
    if (batch.empty()) continue;
    AC_ASSIGN_OR_RETURN(const auto receptions, domains.transmit_together(batch));
    for (std::size_t b = 0; b < of.size(); ++b)
      st.log[static_cast<std::size_t>(of[b])].delivered += domains.deliver(now, *batch[b], receptions[b], interval);
  }
  return ok_status();
}

}  // namespace autocast::sim
