#include "sim/cooperation.h"

#include <algorithm>

#include "perception/fusion.h"
#include "sim/cooperation_impl.h"
#include "sim/planning.h"

namespace autocast::sim {

bool Cooperation::Impl::has_collider() const {
  const auto k = static_cast<std::size_t>(collider_sensor.value);
  return k < plan->actors.size() && plan->actors[k].role == Role::kCollider;
}

Cooperation::Cooperation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Cooperation::~Cooperation() = default;

bool Cooperation::drives(std::size_t actor) const {
  for (const auto& a : impl_->agents)
    if (a.actor == actor) return true;
  return false;
}

void Cooperation::commands(Time dt, std::vector<ActorCommand>& out) {
  if (impl_->last_decision.ns < 0) return;  // nothing planned yet: the first step follows the script
  for (auto& a : impl_->agents) {
    if (!a.planned) continue;
    const planner::ControlCommand c = a.agent.step(dt);
    out.push_back({a.actor, c.pose, c.speed_mps});
  }
}

Expected<std::vector<SensorSlot>> Cooperation::update_fleet(const WorldSnapshot& world) {
  Impl& m = *impl_;
  const std::size_t before = m.fleet.size();
  AC_ASSIGN_OR_RETURN(const FleetChanges changes, m.fleet.update(world));
  for (SensorSlot s : changes.released) {
    for (RsuState& r : m.rsu.states) r.forget(s);
    if (m.distributed) m.distributed->forget(s);
  }
  for (SensorSlot s : changes.reused) {
    m.medium->reset_node(m.fleet.node_of(s).value);
    m.data_plane->reset_node(m.fleet.node_of(s).value);
  }
  m.medium->resize(changes.nodes);
  m.data_plane->resize(changes.nodes);
  std::vector<SensorSlot> joined = changes.reused;
  for (std::size_t k = before; k < m.fleet.size(); ++k) joined.push_back(SensorSlot{static_cast<int>(k)});
  m.tenure.resize(m.fleet.size());
  for (SensorSlot s : joined) {
    m.tenure[static_cast<std::size_t>(s.value)] = m.joins++;
    m.equipped.insert(m.fleet[s].name);
  }
  // The actors' frames start with the first decision interval.
  if (m.last_decision.ns < 0)
    for (std::size_t k = 0; k < m.fleet.actor_slots(); ++k) joined.push_back(SensorSlot{static_cast<int>(k)});
  std::sort(joined.begin(), joined.end());
  for (SensorSlot s : joined) m.fleet[s].lidar_dead = m.faults.lidar_dead(m.fleet[s].id, s == m.ego_sensor);
  for (SensorSlot s : joined) m.misbehaviour.join(s, m.fleet);
  return joined;
}

Time Cooperation::frame_period() const { return Time::from_seconds(1.0 / impl_->config.perception.rotation_hz); }

Time Cooperation::next_frame(SensorSlot slot, Time t) const {
  const Time phase = impl_->fleet[slot].phase, period = frame_period();
  if (t <= phase) return phase;
  const std::int64_t n = (t - phase).ns / period.ns;
  const Time at = phase + period * n;
  return at == t ? at : at + period;
}

std::uint64_t Cooperation::tenure(SensorSlot slot) const { return impl_->tenure.at(static_cast<std::size_t>(slot.value)); }

const std::string& Cooperation::vehicle_name(SensorSlot slot) const { return impl_->fleet[slot].name; }

Expected<bool> Cooperation::sense(SensorSlot slot, const WorldSnapshot& world) {
  Impl& m = *impl_;
  FleetVehicle& v = m.fleet[slot];
  const VehicleState* self = world.find(v.id);
  if (!v.present || !self) return false;
  AC_TRY(m.sensing.update_scene(world));
  if (v.lidar_dead) {  // fault.lidar_failure: the vehicle takes part, but its sensor gives nothing
    v.tracks.clear();
    v.sensor_pose = v.lidar.sensor_pose(*self);
    v.captured = world.time;
    return true;
  }
  sim::sense(v, *self, world.time, m.sensing.context());
  return true;
}

Status Cooperation::sense_all(std::span<const SensorSlot> slots, const WorldSnapshot& world, std::vector<bool>& sensed) {
  Impl& m = *impl_;
  sensed.assign(slots.size(), false);
  AC_TRY(m.sensing.update_scene(world));  // the one commit, before any tracing
  std::vector<std::uint8_t> out(slots.size(), 0);  // not vector<bool>: written from several threads
  const SensingContext ctx = m.sensing.context();
  m.pool->for_each(slots.size(), [&](std::size_t i) {
    FleetVehicle& v = m.fleet[slots[i]];
    const VehicleState* self = world.find(v.id);
    if (!v.present || !self) return;
    out[i] = 1;
    if (v.lidar_dead) {
      v.tracks.clear();
      v.sensor_pose = v.lidar.sensor_pose(*self);
      v.captured = world.time;
      return;
    }
    sim::sense(v, *self, world.time, ctx);
  });
  for (std::size_t i = 0; i < slots.size(); ++i) sensed[i] = out[i] != 0;
  return ok_status();
}

void Cooperation::Impl::update_antennas() {
  std::vector<Eigen::Vector3d> antennas(static_cast<std::size_t>(medium->n_nodes()), Eigen::Vector3d(1e6, 1e6, 0));
  for (std::size_t k = 0; k < fleet.size(); ++k) {
    const FleetVehicle& v = fleet.vehicles()[k];
    if (v.present) antennas[static_cast<std::size_t>(fleet.node_of(SensorSlot{static_cast<int>(k)}).value)] = v.lidar.sensor_pose(v.state).translation();
  }
  if (rsu.rsu_is_ego) {
    antennas[static_cast<std::size_t>(fleet.rsu_node().value)] = antennas[static_cast<std::size_t>(fleet.node_of(ego_sensor).value)];
  } else {
    for (std::size_t r = 0; r < rsu.rsus.size(); ++r)
      antennas[static_cast<std::size_t>(fleet.rsu_node(static_cast<int>(r)).value)] =
          Eigen::Vector3d(rsu.rsus[r].x(), rsu.rsus[r].y(), config.cooperation.rsu_height_m);
  }
  medium->update_links(antennas, sensing.scene.get());
}

Trajectory Cooperation::Impl::broadcast_of(SensorSlot s, Time now) const {
  for (const auto& a : agents)
    if (a.sensor == s) {
      const Trajectory intent = a.agent.intent(now + Time::from_seconds(control.relevance.horizon_s));
      return intended_trajectory(fleet[s], &intent, now, control);
    }
  return intended_trajectory(fleet[s], nullptr, now, control);
}

Status SensingStage::update_scene(const WorldSnapshot& world) {
  if (scene_time == world.time) return ok_status();
  AC_TRY(scene->update(world));
  scene_time = world.time;
  return ok_status();
}

Status Cooperation::decide(const WorldSnapshot& world) {
  Impl& m = *impl_;
  const Time now = world.time;
  m.last_decision = now;
  m.update_antennas();
  AC_TRY(m.mode->interval(m, now));  // share, deliver or nothing (sim/modes.h)
  m.plan_agents(now);
  // Received objects expire as they do at the ego's fusion (fusion.inbox_lifetime_s).
  for (FleetVehicle& v : m.fleet.vehicles())
    if (v.present)
      std::erase_if(v.inbox, [&](const auto& kv) { return now - kv.second.capture_time > m.config.cooperation.inbox_lifetime; });
  m.figures.observe_interval(m.fleet, world, m.config.cooperation.inbox_lifetime);
  return ok_status();
}

void Cooperation::Impl::plan_agents(Time now) {
  for (std::size_t k = 0; k < agents.size(); ++k) {
    AgentSlot& a = agents[k];
    if (now < a.enter) continue;  // not in the world yet
    FleetVehicle& self = fleet[a.sensor];
    const bool is_ego = ego_agent && k == *ego_agent;
    PlannerInput in = is_ego && mode->fuses() ? fused_input(self, fleet, now, config.cooperation.inbox_lifetime,
                                                      perception::FusionConfig{config.cooperation.duplicate_gate_m},
                                                      misbehaviour.defense())
                                        : own_input(self);
    if (is_ego) {
      misbehaviour.count_defense(in, log.stats.defense);
      if (has_collider()) {  // a --sumocfg ego has none: no awareness or reaction time
        const ColliderSeen seen = collider_seen(in, fleet[collider_sensor].id);
        awareness.observe(now, seen.own, seen.shared);
      }
      log.stats.fused += in.shared;
      log.stats.staleness_ms_sum += in.staleness_ms_sum;
    }
    std::vector<planner::ReceivedTrajectory> heard;
    if (config.planner.use_trajectories && a.agent.params().avoid)
      for (std::size_t j = 0; j < fleet.size(); ++j)
        if (self.heard[j] && fleet.vehicles()[j].present)
          heard.push_back({fleet.vehicles()[j].id, *self.heard[j], fleet.vehicles()[j].state.length_m, fleet.vehicles()[j].state.width_m});
    if (a.sync) sync_to_ego(a);
    a.agent.plan(now, in.tracks, heard);
    a.planned = true;
  }
}

// The reference's red-light runner: closed-loop on the ego's actual state each interval.
void Cooperation::Impl::sync_to_ego(AgentSlot& a) {
  if (!ego_agent) return;
  const AgentSlot& ego_slot = agents[*ego_agent];
  const ActorPlan& self = plan->actors[a.actor];
  const ActorPlan& ego = plan->actors[ego_slot.actor];
  if (self.conflict_s_m < 0 || ego.conflict_s_m < 0) return;
  const planner::ControllerState& ego_now = ego_slot.agent.state();
  const planner::ControllerState& own = a.agent.state();
  planner::ArrivalSyncInput in;
  in.own_distance_m = self.conflict_s_m - self.path.project(own.pose.position());
  in.own_speed_mps = own.speed_mps;
  in.reference_distance_m = ego.conflict_s_m - ego.path.project(ego_now.pose.position());
  in.reference_speed_mps = ego_now.speed_mps;
  in.delta_s = config.actors.delta_s;
  // A standing ego's time-to-point is infinite (the reference's runner then stops as well, for good):
  // taken at a share of its route speed, an ego 90 m back that waits still sees the runner pass.
  planner::ArrivalSyncParams p = sync;
  p.reference_floor_mps = config.actors.sync_ego_floor_ratio * ego.speed_mps;
  in.base_speed_mps = self.speed_mps;
  in.dt_s = config.run.decision_interval.seconds();
  a.agent.set_target_speed(planner::synced_speed(p, *a.sync, in));
}

void Cooperation::fill(results::RunResult& r, std::vector<results::ScheduleRow>& schedules,
                       std::vector<results::DeliveryRow>& deliveries) const {
  const Impl& m = *impl_;
  if (m.ego_agent && m.has_collider()) m.awareness.fill(r);
  m.log.stats.fill(r, m.mode->shares());
  m.figures.fill(r);
  m.mode->fill(r);
  schedules = m.log.schedule_rows;
  deliveries = m.log.delivery_rows;
}

}  // namespace autocast::sim

