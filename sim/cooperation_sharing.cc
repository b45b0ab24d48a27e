// The RSUs' domains in one decision interval (RSU -> scheduler -> data plane -> the receivers'
// inboxes, with the interval's rows and figures), then distributed AutoCast's regions where no RSU
// serves (sim/distributed.h), which schedule through the same plan / transmit / deliver.
#include <algorithm>

#include "perception/fusion.h"
#include "scheduler/registry.h"
#include "sim/cooperation_impl.h"

namespace autocast::sim {

// RSU -> scheduler -> data plane -> the receivers' inboxes, with the interval's rows and figures;
// then distributed AutoCast's regions, where no RSU serves.
Status Cooperation::Impl::share_objects(Time now, const std::vector<ControlMessage>& messages) {
  const std::optional<SensorSlot> own = rsu.rsu_is_ego ? std::optional<SensorSlot>(ego_sensor) : std::nullopt;
  if (!faults.rsu_down(now)) {  // fault.rsu_down_s: nothing heard, nothing scheduled
    for (std::size_t r = 0; r < rsu.states.size(); ++r) {
      const RadioNode node = fleet.rsu_node(static_cast<int>(r));
      hear_object_maps(rsu.states[r], fleet, messages, own,
                       [this, node](SensorSlot s) { return control_chance(fleet.node_of(s), node); }, control_rng);
    }
    const std::uint64_t interval = rsu.intervals++;
    for (std::size_t r = 0; r < rsu.states.size(); ++r) AC_TRY(schedule_domain(now, r, interval));
  }
  if (distributed) AC_TRY(distributed->interval(now, fleet, messages, rsu.rsus, *this));
  return ok_status();
}

RsuConfig Cooperation::Impl::rsu_config() const {
  return RsuConfig{config.radio.domain_radius_m, config.radio.guard_speed_mps * config.run.decision_interval.seconds(), {}};
}

std::vector<bool> Cooperation::Impl::scheduler_reach() const {
  if (distributed) return {};  // regions may form anywhere outside the RSUs' domains: every map counts
  const RsuConfig rc = rsu_config();
  return within_reach(fleet, rsu.rsu_is_ego ? std::vector<Eigen::Vector2d>{fleet[ego_sensor].state.pose.position()} : rsu.rsus,
                      rc.domain_radius_m + rc.guard_m);
}

// One RSU's domain: its problem, the schedule over the lossy channel, the data plane on the RSU's
// own channel (no other domain on air), the inboxes.
Status Cooperation::Impl::schedule_domain(Time now, std::size_t r, std::uint64_t interval) {
  const RadioNode rsu_node = fleet.rsu_node(static_cast<int>(r));
  const Eigen::Vector2d rsu_pos = rsu.rsu_is_ego ? fleet[ego_sensor].state.pose.position() : rsu.rsus[r];
  RsuConfig rc = rsu_config();
  for (std::size_t o = 0; o < rsu.rsus.size(); ++o)
    if (o != r) rc.other_rsus.push_back(rsu.rsus[o]);
  AC_ASSIGN_OR_RETURN(auto frames, scheduler::make_frames(config.radio.rate_bps, config.run.decision_interval, config.radio.frames));
  DomainProblem dp = scheduling_problem(rsu.states[r], fleet, rsu_pos, rc,
                                        [this](SensorSlot a, SensorSlot b) { return chance(a, b); }, std::move(frames));
  if (dp.problem.objects.empty()) return ok_status();
  // One stream per (interval, RSU); with one RSU the stream of the interval, as before RSUs were many.
  const std::uint64_t seed = RngStream(config.run.seed, "scheduler", interval * rsu.states.size() + r).next_u64();
  const std::optional<SensorSlot> own = rsu.rsu_is_ego ? std::optional<SensorSlot>(ego_sensor) : std::nullopt;
  AC_ASSIGN_OR_RETURN(const auto planned, plan_domain(now, std::move(dp), rsu_node, own, seed, control_rng));
  if (!planned) return ok_status();
  AC_ASSIGN_OR_RETURN(const std::vector<Reception> receptions, data_plane->transmit(*medium, planned->packets, planned->dp.problem));
  deliver(now, *planned, receptions, interval);
  return ok_status();
}

// The domain's schedule goes out over the lossy channel: a vehicle that misses it does not transmit.
Expected<std::optional<PlannedDomain>> Cooperation::Impl::plan_domain(Time now, DomainProblem dp, RadioNode scheduler_node,
                                                               std::optional<SensorSlot> own, std::uint64_t scheduler_seed,
                                                               RngStream& rng) {
  const scheduler::SchedulingProblem& problem = dp.problem;
  if (problem.objects.empty()) return std::optional<PlannedDomain>();
  for (const auto& o : problem.objects)
    for (const auto& in : o.interests) log.stats.requested_reward += in.reward;
  scheduler::SchedulerOptions opt;
  opt.seed = scheduler_seed;
  AC_ASSIGN_OR_RETURN(const scheduler::Schedule schedule, schedule_with->schedule(problem, opt));

  std::vector<bool> sends(dp.domain.size(), false);
  std::vector<int> owner_node(dp.domain.size());
  for (std::size_t d = 0; d < dp.domain.size(); ++d) {
    owner_node[d] = fleet.node_of(dp.domain[d]).value;
    sends[d] = (own && dp.domain[d] == *own) ||  // the cluster head has its own schedule
               rng.bernoulli(faults.schedule_chance(delivery_probability(scheduler_node, fleet.node_of(dp.domain[d]))));
  }
  PlannedDomain out;
  for (std::size_t f = 0; f < schedule.frames.size(); ++f)
    for (const auto& tx : schedule.frames[f]) {
      const auto& obj = problem.objects[static_cast<std::size_t>(tx.object)];
      results::ScheduleRow row{now.seconds(), static_cast<int>(f), fleet[dp.domain[static_cast<std::size_t>(obj.owner)]].name, obj.id.value, {}, 0.0};
      for (const auto& in : obj.interests) {
        row.receivers.push_back(fleet[dp.domain[static_cast<std::size_t>(in.receiver)]].name);
        row.reward += in.reward;
      }
      log.stats.scheduled_reward += row.reward;
      log.stats.intended += static_cast<long long>(obj.interests.size());
      out.scheduled += static_cast<long long>(obj.interests.size());
      log.schedule_rows.push_back(std::move(row));
    }
  out.packets = packets_of(problem, schedule, owner_node, sends);
  out.dp = std::move(dp);
  return std::optional<PlannedDomain>(std::move(out));
}

long long Cooperation::Impl::deliver(Time now, const PlannedDomain& p, const std::vector<Reception>& receptions, std::uint64_t interval) {
  const DomainProblem& dp = p.dp;
  long long delivered = 0;
  figures.observe_channel(fleet, *medium, data_plane->last_on_air(), dp, static_cast<long long>(p.packets.size()), receptions);
  for (const Reception& r : receptions) {
    const std::optional<SensorSlot> receiver = fleet.slot_of(RadioNode{r.receiver_node});
    if (!receiver) continue;
    const auto& obj = dp.problem.objects[static_cast<std::size_t>(p.packets[static_cast<std::size_t>(r.packet)].object)];
    double y = 0;
    for (const auto& in : obj.interests)
      if (dp.domain[static_cast<std::size_t>(in.receiver)] == *receiver) y = in.reward;
    if (y <= 0) continue;  // log the receivers the object was scheduled for
    const SensorSlot sender = dp.domain[static_cast<std::size_t>(obj.owner)];
    results::DeliveryRow d{now.seconds(), fleet[sender].name, fleet[*receiver].name, obj.id.value, obj.size_bytes, r.delivered, {}, {}, {}};
    const perception::Track* track = nullptr;  // the sender's latest track of that object
    for (const auto& tr : misbehaviour.shared_tracks(fleet, sender))
      if (tr.id.value == obj.id.value) track = &tr;
    if (track) {
      d.x_m = track->box.center.x();
      d.y_m = track->box.center.y();
    }
    if (d.delivered) {
      ++delivered;
      d.latency_ms = r.end.seconds() * 1e3;
      log.stats.delivered += 1;
      log.stats.delivered_reward += y;
      log.stats.latency_ms_sum += *d.latency_ms;
      const FleetVehicle& s = fleet[sender];
      figures.add_age((now + r.end - s.captured).seconds() * 1e3);
      if (track) {
        // The receiver gets the sender's latest cloud of that track, in the sender's frame as it measured
        // it, with its capture time and the pose it believes it has.
        perception::SharedObject shared = perception::make_shared(*track, s.id, s.sensor_pose, s.captured);
        shared.sender_pose = faults.shared_pose(s.sensor_pose, s.id, interval);
        fleet[*receiver].inbox[{sender.value, track->id.value}] = std::move(shared);
      }
    }
    log.delivery_rows.push_back(std::move(d));
  }
  return delivered;
}


Expected<std::vector<std::vector<Reception>>> Cooperation::Impl::transmit_together(const std::vector<const PlannedDomain*>& domains) {
  std::vector<DataPlane::Batch> batches;
  for (const PlannedDomain* p : domains) batches.push_back({&p->packets, &p->dp.problem});
  return data_plane->transmit_together(*medium, batches);
}

}  // namespace autocast::sim
