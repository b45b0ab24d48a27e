#include "sim/cooperation.h"

#include <algorithm>

#include "perception/fusion.h"
#include "scheduler/algorithms.h"
#include "sim/attack.h"
#include "sim/cooperation_impl.h"
#include "sim/planning.h"

namespace autocast::sim {

namespace {
// Whether the run has a collider to be aware of (a --sumocfg ego has none: slot 0 is the ego itself).
bool run_has_collider(const Cooperation::Impl& m) {
  const auto k = static_cast<std::size_t>(m.collider_sensor.value);
  return k < m.plan->actors.size() && m.plan->actors[k].role == Role::kCollider;
}
}  // namespace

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
    const planner::ControlCommand c = a.agent.step(dt);
    out.push_back({a.actor, c.pose, c.speed_mps});
  }
}

Expected<std::vector<SensorSlot>> Cooperation::update_fleet(const WorldSnapshot& world) {
  Impl& m = *impl_;
  const std::size_t before = m.fleet.size();
  AC_ASSIGN_OR_RETURN(const FleetChanges changes, m.fleet.update(world));
  for (SensorSlot s : changes.released) {
    for (RsuState& r : m.rsu_states) r.forget(s);
    for (auto& [id, r] : m.region_states) r.forget(s);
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
  for (SensorSlot s : joined) m.fail_lidar(s);
  for (SensorSlot s : joined) m.mark_attacker(s);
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
  if (m.scene_time != world.time) {
    AC_TRY(m.scene->update(world));
    m.scene_time = world.time;
  }
  if (v.lidar_dead) {  // fault.lidar_failure: the vehicle takes part, but its sensor gives nothing
    v.tracks.clear();
    v.sensor_pose = v.lidar.sensor_pose(*self);
    v.captured = world.time;
    return true;
  }
  sim::sense(v, *self, world.time, SensingContext{*m.scene, *m.extractor, m.tracker, m.steady});
  return true;
}

Status Cooperation::sense_all(std::span<const SensorSlot> slots, const WorldSnapshot& world, std::vector<bool>& sensed) {
  Impl& m = *impl_;
  sensed.assign(slots.size(), false);
  if (m.scene_time != world.time) {  // the one commit, before any tracing
    AC_TRY(m.scene->update(world));
    m.scene_time = world.time;
  }
  std::vector<std::uint8_t> out(slots.size(), 0);  // not vector<bool>: written from several threads
  const SensingContext ctx{*m.scene, *m.extractor, m.tracker, m.steady};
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
  if (rsu_is_ego) {
    antennas[static_cast<std::size_t>(fleet.rsu_node().value)] = antennas[static_cast<std::size_t>(fleet.node_of(ego_sensor).value)];
  } else {
    for (std::size_t r = 0; r < rsus.size(); ++r)
      antennas[static_cast<std::size_t>(fleet.rsu_node(static_cast<int>(r)).value)] =
          Eigen::Vector3d(rsus[r].x(), rsus[r].y(), config.cooperation.rsu_height_m);
  }
  medium->update_links(antennas, scene.get());
}

Trajectory Cooperation::Impl::broadcast_of(SensorSlot s, Time now) const {
  for (const auto& a : agents)
    if (a.sensor == s) {
      const Trajectory intent = a.agent.intent(now + Time::from_seconds(control.relevance.horizon_s));
      return intended_trajectory(fleet[s], &intent, now, control);
    }
  return intended_trajectory(fleet[s], nullptr, now, control);
}

Status Cooperation::decide(const WorldSnapshot& world) {
  Impl& m = *impl_;
  const Time now = world.time;
  m.last_decision = now;
  m.update_antennas();
  if (m.sharing()) {
    std::vector<Trajectory> broadcast(m.fleet.size());
    for (std::size_t j = 0; j < m.fleet.size(); ++j)
      if (m.fleet.vehicles()[j].present) broadcast[j] = m.broadcast_of(SensorSlot{static_cast<int>(j)}, now);
    const auto chance = [&m](SensorSlot from, SensorSlot to) {
      return m.control_chance(m.fleet.node_of(from), m.fleet.node_of(to));
    };
    const std::vector<bool> in_reach = m.scheduler_reach();
    auto messages = control_plane(m.fleet, broadcast, now, m.control, chance, m.control_rng, m.pool.get(), in_reach);
    m.misbehave(now, messages, in_reach);
    AC_TRY(m.share_objects(now, messages));
  } else if (m.config.mode == scenarios::Mode::kOracle) {
    m.oracle(now);
  }
  m.plan_agents(now);
  m.observe_environment(world, now);
  m.observe_interval(world);
  return ok_status();
}

// RSU -> scheduler -> data plane -> the receivers' inboxes, with the interval's rows and figures;
// then distributed AutoCast's regions, where no RSU serves.
Status Cooperation::Impl::share_objects(Time now, const std::vector<ControlMessage>& messages) {
  const std::optional<SensorSlot> own = rsu_is_ego ? std::optional<SensorSlot>(ego_sensor) : std::nullopt;
  if (!config.fault.rsu_down(now)) {  // fault.rsu_down_s: nothing heard, nothing scheduled
    for (std::size_t r = 0; r < rsu_states.size(); ++r) {
      const RadioNode node = fleet.rsu_node(static_cast<int>(r));
      hear_object_maps(rsu_states[r], fleet, messages, own,
                       [this, node](SensorSlot s) { return control_chance(fleet.node_of(s), node); }, control_rng);
    }
    const std::uint64_t interval = intervals++;
    for (std::size_t r = 0; r < rsu_states.size(); ++r) AC_TRY(schedule_domain(now, r, interval));
  }
  if (distributed) AC_TRY(distributed_interval(now, messages));
  return ok_status();
}

RsuConfig Cooperation::Impl::rsu_config() const {
  return RsuConfig{config.radio.domain_radius_m, config.radio.guard_speed_mps * config.run.decision_interval.seconds(), {}};
}

std::vector<bool> Cooperation::Impl::scheduler_reach() const {
  if (distributed) return {};  // regions may form anywhere outside the RSUs' domains: every map counts
  const RsuConfig rc = rsu_config();
  return within_reach(fleet, rsu_is_ego ? std::vector<Eigen::Vector2d>{fleet[ego_sensor].state.pose.position()} : rsus,
                      rc.domain_radius_m + rc.guard_m);
}

// One RSU's domain: its problem, the schedule over the lossy channel, the data plane on the RSU's
// own channel (no other domain on air), the inboxes.
Status Cooperation::Impl::schedule_domain(Time now, std::size_t r, std::uint64_t interval) {
  const RadioNode rsu_node = fleet.rsu_node(static_cast<int>(r));
  const Eigen::Vector2d rsu_pos = rsu_is_ego ? fleet[ego_sensor].state.pose.position() : rsus[r];
  RsuConfig rc = rsu_config();
  for (std::size_t o = 0; o < rsus.size(); ++o)
    if (o != r) rc.other_rsus.push_back(rsus[o]);
  AC_ASSIGN_OR_RETURN(auto frames, scheduler::make_frames(config.radio.rate_bps, config.run.decision_interval, config.radio.frames));
  DomainProblem dp = scheduling_problem(rsu_states[r], fleet, rsu_pos, rc,
                                        [this](SensorSlot a, SensorSlot b) { return chance(a, b); }, std::move(frames));
  if (dp.problem.objects.empty()) return ok_status();
  // One stream per (interval, RSU); with one RSU the stream of the interval, as before RSUs were many.
  const std::uint64_t seed = RngStream(config.run.seed, "scheduler", interval * rsu_states.size() + r).next_u64();
  const std::optional<SensorSlot> own = rsu_is_ego ? std::optional<SensorSlot>(ego_sensor) : std::nullopt;
  AC_ASSIGN_OR_RETURN(const auto planned, plan_domain(now, std::move(dp), rsu_node, own, seed, control_rng));
  if (!planned) return ok_status();
  AC_ASSIGN_OR_RETURN(const std::vector<Reception> receptions, data_plane->transmit(*medium, planned->packets, planned->dp.problem));
  deliver(now, *planned, receptions, interval);
  return ok_status();
}

Expected<std::optional<Cooperation::Impl::PlannedDomain>> Cooperation::Impl::plan_domain(Time now, DomainProblem dp, RadioNode scheduler_node,
                                                                                       std::optional<SensorSlot> own,
                                                                                       std::uint64_t scheduler_seed, RngStream& rng) {
  const scheduler::SchedulingProblem& problem = dp.problem;
  if (problem.objects.empty()) return std::optional<PlannedDomain>();
  for (const auto& o : problem.objects)
    for (const auto& in : o.interests) stats.requested_reward += in.reward;
  scheduler::SchedulerOptions opt;
  opt.seed = scheduler_seed;
  AC_ASSIGN_OR_RETURN(const scheduler::Schedule schedule, scheduler::run_scheduler(config.cooperation.scheduler, problem, opt));

  // The schedule goes out over the lossy channel: a vehicle that misses it does not transmit.
  std::vector<bool> sends(dp.domain.size(), false);
  std::vector<int> owner_node(dp.domain.size());
  for (std::size_t d = 0; d < dp.domain.size(); ++d) {
    owner_node[d] = fleet.node_of(dp.domain[d]).value;
    sends[d] = (own && dp.domain[d] == *own) ||  // the cluster head has its own schedule
               rng.bernoulli(delivery_probability(scheduler_node, fleet.node_of(dp.domain[d])) * (1.0 - config.fault.schedule_loss));
  }
  for (std::size_t f = 0; f < schedule.frames.size(); ++f)
    for (const auto& tx : schedule.frames[f]) {
      const auto& obj = problem.objects[static_cast<std::size_t>(tx.object)];
      results::ScheduleRow row{now.seconds(), static_cast<int>(f), fleet[dp.domain[static_cast<std::size_t>(obj.owner)]].name, obj.id.value, {}, 0.0};
      for (const auto& in : obj.interests) {
        row.receivers.push_back(fleet[dp.domain[static_cast<std::size_t>(in.receiver)]].name);
        row.reward += in.reward;
      }
      stats.scheduled_reward += row.reward;
      stats.intended += static_cast<long long>(obj.interests.size());
      schedule_rows.push_back(std::move(row));
    }
  PlannedDomain out;
  out.packets = packets_of(problem, schedule, owner_node, sends);
  out.dp = std::move(dp);
  return std::optional<PlannedDomain>(std::move(out));
}

long long Cooperation::Impl::deliver(Time now, const PlannedDomain& p, const std::vector<Reception>& receptions, std::uint64_t interval) {
  const DomainProblem& dp = p.dp;
  long long delivered = 0;
  observe_channel(dp, p.packets, receptions);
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
    for (const auto& tr : shared_tracks(sender))
      if (tr.id.value == obj.id.value) track = &tr;
    if (track) {
      d.x_m = track->box.center.x();
      d.y_m = track->box.center.y();
    }
    if (d.delivered) {
      ++delivered;
      d.latency_ms = r.end.seconds() * 1e3;
      stats.delivered += 1;
      stats.delivered_reward += y;
      stats.latency_ms_sum += *d.latency_ms;
      const FleetVehicle& s = fleet[sender];
      cp.add_age((now + r.end - s.captured).seconds() * 1e3);
      if (track) {
        // The receiver gets the sender's latest cloud of that track, in the sender's frame as it measured
        // it, with its capture time and the pose it believes it has.
        perception::SharedObject shared = perception::make_shared(*track, s.id, s.sensor_pose, s.captured);
        shared.sender_pose = shared_pose(s, interval);
        fleet[*receiver].inbox[{sender.value, track->id.value}] = std::move(shared);
      }
    }
    delivery_rows.push_back(std::move(d));
  }
  return delivered;
}

// Distributed AutoCast (chapter 4, §4.5): regions elected and dissolved (sim/clusters.h), each
// leader hears its region's object maps and schedules it like an RSU; the regions of one channel
// transmit in the same interval on one medium, so co-channel regions interfere with each other.
Status Cooperation::Impl::distributed_interval(Time now, const std::vector<ControlMessage>& messages) {
  const std::uint64_t interval = region_intervals++;
  std::vector<ClusterVehicle> present;
  for (std::size_t k = 0; k < fleet.size(); ++k)
    if (const FleetVehicle& v = fleet.vehicles()[k]; v.present) present.push_back({static_cast<int>(k), v.id, v.state.pose.position()});
  const RsuConfig rc = rsu_config();
  const double rsu_reach = rc.domain_radius_m + rc.guard_m;
  const ClusterStep step = update_clusters(clusters, present, rsus, rsu_reach, cluster_config, now);
  for (const Region& r : step.dissolved) {
    region_states.erase(r.id);  // a new leader starts from what it hears itself
    region_log[static_cast<std::size_t>(r.id)].dissolved_s = now.seconds();
  }
  for (const Region& r : clusters.regions)
    if (std::find(step.elected.begin(), step.elected.end(), r.id) != step.elected.end()) {
      AC_CHECK(static_cast<std::size_t>(r.id) == region_log.size());  // ids count elections
      region_log.push_back({r.id, fleet[SensorSlot{r.leader}].name, r.center.x(), r.center.y(), r.cell, r.channel, now.seconds(), {}, 0, 0});
    }
  struct Planned {
    int region;
    PlannedDomain domain;
  };
  std::vector<Planned> planned;
  for (const Region& r : clusters.regions) {  // by id
    const SensorSlot leader{r.leader};
    const RadioNode node = fleet.node_of(leader);
    RsuState& heard = region_states[r.id];
    hear_object_maps(heard, fleet, messages, leader, [this, node](SensorSlot s) { return control_chance(fleet.node_of(s), node); },
                     cluster_rng);
    std::vector<SensorSlot> members;
    for (const int s : step.members(r.id)) members.push_back(SensorSlot{s});
    AC_ASSIGN_OR_RETURN(auto frames, scheduler::make_frames(config.radio.rate_bps, config.run.decision_interval, config.radio.frames));
    DomainProblem dp = scheduling_problem(heard, fleet, std::move(members), [this](SensorSlot a, SensorSlot b) { return chance(a, b); },
                                          std::move(frames));
    const std::uint64_t seed = RngStream(config.run.seed, "cluster_scheduler", interval * 1'000'003ULL + static_cast<std::uint64_t>(r.id)).next_u64();
    const std::size_t rows_before = schedule_rows.size();
    AC_ASSIGN_OR_RETURN(auto p, plan_domain(now, std::move(dp), node, leader, seed, cluster_rng));
    if (!p) continue;
    for (std::size_t k = rows_before; k < schedule_rows.size(); ++k)
      region_log[static_cast<std::size_t>(r.id)].scheduled += static_cast<long long>(schedule_rows[k].receivers.size());
    planned.push_back({r.id, std::move(*p)});
  }
  for (const int channel : {0, 1}) {
    std::vector<DataPlane::Batch> batches;
    std::vector<const Planned*> of;
    for (const Planned& p : planned)
      if (region_log[static_cast<std::size_t>(p.region)].channel == channel) {
        batches.push_back({&p.domain.packets, &p.domain.dp.problem});
        of.push_back(&p);
      }
    if (batches.empty()) continue;
    AC_ASSIGN_OR_RETURN(const auto receptions, data_plane->transmit_together(*medium, batches));
    for (std::size_t b = 0; b < of.size(); ++b)
      region_log[static_cast<std::size_t>(of[b]->region)].delivered += deliver(now, of[b]->domain, receptions[b], interval);
  }
  return ok_status();
}

void Cooperation::Impl::oracle(Time now) {
  if (plan->actors.empty() || !config.equip.ego.empty()) {  // a SUMO configuration: every equipped vehicle is one
    for (std::size_t k = 0; k < fleet.size(); ++k)
      if (fleet.vehicles()[k].present) oracle_to(SensorSlot{static_cast<int>(k)}, now);
    return;
  }
  oracle_to(ego_sensor, now);
}

void Cooperation::Impl::oracle_to(SensorSlot receiver, Time now) {
  // Every object relevant to the receiver, from every other vehicle, delivered at once.
  FleetVehicle& ego = fleet[receiver];
  const Trajectory te = broadcast_of(receiver, now);
  for (std::size_t i = 0; i < fleet.size(); ++i) {
    const FleetVehicle& v = fleet.vehicles()[i];
    if (SensorSlot{static_cast<int>(i)} == receiver || !v.present) continue;
    for (const auto& tr : v.tracks) {
      if (tr.truth_vehicle == ego.id) continue;
      if (!perception::relevance(te, ego.state.length_m, ego.state.width_m, tr, now, control.relevance).can_collide) continue;
      ego.inbox[{static_cast<int>(i), tr.id.value}] = perception::make_shared(tr, v.id, v.sensor_pose, v.captured);
    }
  }
}

// fault.lidar_failure: whether the vehicle's LiDAR is dead, drawn once per vehicle (never the ego's).
void Cooperation::Impl::fail_lidar(SensorSlot s) {
  FleetVehicle& v = fleet[s];
  v.lidar_dead = config.fault.lidar_failure > 0 && s != ego_sensor &&
                 RngStream(config.run.seed, "fault.lidar", static_cast<std::uint64_t>(v.id.value)).bernoulli(config.fault.lidar_failure);
}

// The pose a sender shares its objects with: its sensor pose, off by its self-localisation error
// (fault.pose_sigma_m, fault.yaw_sigma_deg), drawn per sender and interval, the same for every receiver.
Eigen::Isometry3d Cooperation::Impl::shared_pose(const FleetVehicle& s, std::uint64_t interval) const {
  const auto& f = config.fault;
  if (f.pose_sigma_m <= 0 && f.yaw_sigma_deg <= 0) return s.sensor_pose;
  RngStream rng(config.run.seed, "fault.pose", static_cast<std::uint64_t>(s.id.value) * 1'000'003ULL + interval);
  const double dx = rng.normal(0, f.pose_sigma_m), dy = rng.normal(0, f.pose_sigma_m);
  const double dyaw = rng.normal(0, f.yaw_sigma_deg) * kPi / 180.0;
  return Eigen::Translation3d(dx, dy, 0) * s.sensor_pose * Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ());
}

// attack.sender names actors; attack.share draws each background vehicle (seed, "attack", vehicle id).
void Cooperation::Impl::mark_attacker(SensorSlot s) {
  attacker.resize(fleet.size(), false);
  const FleetVehicle& v = fleet[s];
  const auto& a = config.attack;
  attacker[static_cast<std::size_t>(s.value)] =
      a.kind != scenarios::AttackKind::kNone &&
      (std::find(attacker_actors.begin(), attacker_actors.end(), s) != attacker_actors.end() ||
       (v.background() && a.share > 0 &&
        RngStream(config.run.seed, "attack", static_cast<std::uint64_t>(v.id.value)).bernoulli(a.share)));
}

// Each attacker's object map and what it will send, in place of its honest ones (sim/attack.h).
void Cooperation::Impl::misbehave(Time now, std::vector<ControlMessage>& messages, const std::vector<bool>& in_reach) {
  advertised.clear();
  for (ControlMessage& msg : messages) {
    const auto slot = static_cast<std::size_t>(msg.sender.value);
    if (slot >= attacker.size() || !attacker[slot]) continue;
    const FleetVehicle& v = fleet[msg.sender];
    const std::optional<Trajectory>& ego = v.heard[static_cast<std::size_t>(ego_sensor.value)];
    if (config.attack.kind == scenarios::AttackKind::kPhantom && ego && !phantoms.contains(v.id.value))
      if (auto p = phantom_poses(*ego, now, config.attack); !p.empty()) phantoms[v.id.value] = std::move(p);  // a route heard
    const auto poses = phantoms.find(v.id.value);
    const bool has_collider = plan->actors[static_cast<std::size_t>(collider_sensor.value)].role == Role::kCollider;
    ForgedTracks f = forge_tracks(v.tracks, config.attack, has_collider ? fleet[collider_sensor].id : VehicleId{},
                                  ego ? ego->at(now).position() : fleet[ego_sensor].state.pose.position(),
                                  poses == phantoms.end() ? std::span<const Pose2>{} : std::span<const Pose2>(poses->second),
                                  v.state.z_m, now);
    msg.objects = object_map(fleet, msg.sender, f.tracks, f.forged, now, control, SharedProbes{}, in_reach);
    for (std::size_t k = 0; k < f.tracks.size(); ++k)
      if (f.forged[k]) forged.insert({v.id.value, f.tracks[k].id.value});
    advertised[msg.sender.value] = std::move(f.tracks);
  }
}

const std::vector<perception::Track>& Cooperation::Impl::shared_tracks(SensorSlot s) const {
  const auto it = advertised.find(s.value);
  return it == advertised.end() ? fleet[s].tracks : it->second;
}

// The defence's verdicts at the ego, split by whether the object was forged.
void Cooperation::Impl::count_defense(const PlannerInput& in) {
  if (!config.defense.plausibility) return;
  results::DefenseCounts& c = stats.defense ? *stats.defense : stats.defense.emplace();
  rejected.clear();
  for (const auto& k : in.checked) {
    if (k.verdict == perception::Verdict::kOwn) continue;
    const bool bad = forged.contains({k.sender.value, k.source.value}), no = perception::rejected(k.verdict);
    if (no) rejected.insert({k.sender.value, k.source.value});
    (bad ? c.malicious : c.honest) += 1;
    (bad ? c.malicious_rejected : c.honest_rejected) += no ? 1 : 0;
  }
}

void Cooperation::Impl::plan_agents(Time now) {
  for (std::size_t k = 0; k < agents.size(); ++k) {
    AgentSlot& a = agents[k];
    FleetVehicle& self = fleet[a.sensor];
    const bool is_ego = ego_agent && k == *ego_agent;
    const perception::PlausibilityConfig defense{config.defense.support_m, config.defense.witnesses, config.defense.around_m,
                                                 config.perception.range_m, config.defense.free_rays,
                                                 config.defense.ground_clear_m};
    PlannerInput in = is_ego && fuses() ? fused_input(self, fleet, now, config.cooperation.inbox_lifetime,
                                                      perception::FusionConfig{config.cooperation.duplicate_gate_m},
                                                      config.defense.plausibility ? &defense : nullptr)
                                        : own_input(self);
    if (is_ego) {
      count_defense(in);
      if (run_has_collider(*this)) {  // a --sumocfg ego has none: no awareness or reaction time
        const ColliderSeen seen = collider_seen(in, fleet[collider_sensor].id);
        awareness.observe(now, seen.own, seen.shared);
      }
      stats.fused += in.shared;
      stats.staleness_ms_sum += in.staleness_ms_sum;
    }
    std::vector<planner::ReceivedTrajectory> heard;
    if (config.planner.use_trajectories && a.agent.params().avoid)
      for (std::size_t j = 0; j < fleet.size(); ++j)
        if (self.heard[j] && fleet.vehicles()[j].present)
          heard.push_back({fleet.vehicles()[j].id, *self.heard[j], fleet.vehicles()[j].state.length_m, fleet.vehicles()[j].state.width_m});
    a.agent.plan(now, in.tracks, heard);
  }
}

void Cooperation::fill(results::RunResult& r, std::vector<results::ScheduleRow>& schedules,
                       std::vector<results::DeliveryRow>& deliveries) const {
  const Impl& m = *impl_;
  if (m.ego_agent && run_has_collider(m)) m.awareness.fill(r);
  m.stats.fill(r, m.sharing());
  r.awareness_ratio = m.env_awareness.result();
  if (r.awareness_ratio) r.collective_perception = m.cp.result();  // the same runs: equipped vehicles were sampled
  schedules = m.schedule_rows;
  deliveries = m.delivery_rows;
}

}  // namespace autocast::sim
