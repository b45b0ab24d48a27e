#include "sim/cooperation.h"

#include <algorithm>

#include "perception/fusion.h"
#include "perception/objects.h"
#include "perception/scene.h"
#include "perception/tracking.h"
#include "perception/visible_area.h"
#include "planner/agent.h"
#include "radio_models/link_budget.h"
#include "radio_models/medium.h"
#include "radio_models/per.h"
#include "results/awareness.h"
#include "results/v2x_stats.h"
#include "scheduler/algorithms.h"
#include "sim/control_plane.h"
#include "sim/core/rng.h"
#include "sim/data_plane.h"
#include "sim/planning.h"
#include "sim/rsu.h"
#include "sim/sensing.h"

namespace autocast::sim {

struct AgentSlot {
  std::size_t actor = 0;
  SensorSlot sensor;  // its own sensor
  planner::Agent agent;
};

struct Cooperation::Impl {
  scenarios::RunConfig config;
  const ScenarioPlan* plan = nullptr;
  std::unique_ptr<perception::Scene> scene;
  Time scene_time{-1};
  std::unique_ptr<perception::DrivableMap> map;
  std::unique_ptr<perception::ObjectExtractor> extractor;
  perception::Tracker tracker;
  SteadyVelocity steady;
  Fleet fleet;
  std::vector<std::uint64_t> tenure;  // by slot: which holder (counts joins)
  std::uint64_t joins = 0;
  std::vector<AgentSlot> agents;
  std::optional<std::size_t> ego_agent;
  SensorSlot ego_sensor{0}, collider_sensor{0};
  ControlPlaneConfig control;
  // Radio.
  std::unique_ptr<radio::Medium> medium;
  std::unique_ptr<DataPlane> data_plane;
  radio::PerModel per;
  Eigen::Vector2d rsu{0, 0};
  bool rsu_is_ego = false;
  RsuState rsu_state;
  RngStream control_rng{1};
  std::uint64_t intervals = 0;
  // Outcome bookkeeping.
  results::Awareness awareness;
  results::V2xStats stats;
  std::vector<results::ScheduleRow> schedule_rows;
  std::vector<results::DeliveryRow> delivery_rows;
  Time last_decision{-1};

  Impl(const scenarios::RunConfig& c, perception::LidarConfig lidar, Time period, radio::PerModel p)
      : config(c), fleet(std::move(lidar), c.run.seed, period, c.perception.phase == scenarios::LidarPhase::kRandom), per(p) {}

  bool sharing() const { return config.mode == scenarios::Mode::kAutocast; }
  bool fuses() const { return config.mode == scenarios::Mode::kAutocast || config.mode == scenarios::Mode::kOracle; }
  // The link's chance without interference: what the RSU plans with and what decides control messages
  // (the chapter's schedule is interference-free; under CSMA/SPS the data plane's real SINR differs).
  double delivery_probability(RadioNode tx, RadioNode rx) const {
    const double signal = medium->rx_power_dbm(tx.value, rx.value, config.radio.tx_power_dbm);
    return 1.0 - per.per(radio::sinr_db(signal, 0.0, medium->noise_dbm(config.radio.bandwidth_hz)));
  }
  double chance(SensorSlot from, SensorSlot to) const { return delivery_probability(fleet.node_of(from), fleet.node_of(to)); }
  void update_antennas();
  void autocast_interval(Time now);
  Status share_objects(Time now, const std::vector<ControlMessage>& messages);
  void oracle(Time now);
  void plan_agents(Time now);
  Trajectory broadcast_of(SensorSlot s, Time now) const;
};

Cooperation::Cooperation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Cooperation::~Cooperation() = default;

namespace {

perception::LidarConfig lidar_config(const scenarios::PerceptionConfig& p) {
  perception::LidarConfig lc;
  lc.model = p.lidar_model;
  lc.azimuth_resolution_deg = p.azimuth_deg;
  lc.max_range_m = p.range_m;
  lc.mount_above_roof_m = p.mount_m;
  lc.rotation_hz = p.rotation_hz;
  lc.range_noise_m = p.range_noise_m;
  lc.dropout = p.dropout;
  return lc;
}

planner::AgentParams agent_params(const scenarios::RunConfig& c, const scenarios::ActorSpec& spec,
                                  const scenarios::VTypeSpec& vt, double speed_mps) {
  planner::AgentParams ap;
  ap.avoid = spec.avoid;
  ap.planner.speed.target_speed_mps = speed_mps;
  ap.planner.conflict.moving_speed_mps = c.planner.moving_speed_mps;
  ap.planner.obstacles.moving_speed_mps = c.planner.moving_speed_mps;
  ap.planner.obstacles.clearance_m = c.planner.clearance_m;
  ap.planner.search.body_offset_m = std::max(0.0, vt.length_m / 2 - vt.width_m / 2);
  ap.planner.conflict.time_margin_s = c.planner.time_margin_s;
  // Predict others as far ahead as relevance looks (the chapter's 8 s horizon), so a fast collider
  // is a conflict before the ego reaches the junction, not once it is in it.
  ap.planner.conflict.horizon_s = c.cooperation.relevance_horizon_s;
  ap.planner.conflict_hold_s = c.planner.conflict_hold_s;
  ap.controller.max_brake_mps2 = c.planner.max_brake_mps2;
  return ap;
}

// The RSU: at the junction nearest the conflict point, or the ego as cluster head.
Status place_rsu(Cooperation::Impl& m, const RoadNetwork& net, const ScenarioPlan& plan) {
  const Junction* nearest = nullptr;
  double best = 1e300;
  for (const auto& j : net.junctions) {
    if (j.id.empty() || j.id[0] == ':' || j.outline.size() < 3) continue;
    const double d = (j.center - plan.conflict_point).norm();
    if (d < best) {
      best = d;
      nearest = &j;
    }
  }
  const auto placement = m.config.cooperation.rsu;
  const bool junction_ok = nearest && best < m.config.cooperation.rsu_max_offset_m;
  if (placement == scenarios::RsuPlacement::kJunction && !junction_ok)
    return Error{"--set rsu = junction: no junction within rsu.max_offset_m = " +
                 std::to_string(m.config.cooperation.rsu_max_offset_m) + " m of the conflict point"};
  m.rsu_is_ego = placement == scenarios::RsuPlacement::kClusterHead || (placement == scenarios::RsuPlacement::kAuto && !junction_ok);
  if (!m.rsu_is_ego) m.rsu = nearest->center;
  return ok_status();
}

}  // namespace

Expected<std::unique_ptr<Cooperation>> Cooperation::create(const scenarios::Scenario& sc, const RoadNetwork& net,
                                                           const ScenarioPlan& plan) {
  const scenarios::RunConfig& c = sc.config;
  auto per = radio::PerModel::logistic(radio::RadioTech::kLteV2x, c.radio.mcs);
  if (!per) return Error{"--set radio.mcs = " + std::to_string(c.radio.mcs) + ": " + per.error().message};
  const Time period = Time::from_seconds(1.0 / c.perception.rotation_hz);
  auto impl = std::make_unique<Impl>(c, lidar_config(c.perception), period, *per);
  Impl& m = *impl;
  m.plan = &plan;
  m.control_rng = RngStream(c.run.seed, "control_plane");
  m.steady = {c.perception.steady_min_hits, c.perception.steady_sigma_ratio, c.perception.steady_covered_ratio};
  AC_ASSIGN_OR_RETURN(m.scene, perception::Scene::build(net));
  AC_ASSIGN_OR_RETURN(perception::DrivableMap dmap,
                      perception::DrivableMap::build(net, c.perception.drivable_cell_m, c.perception.drivable_margin_m));
  m.map = std::make_unique<perception::DrivableMap>(std::move(dmap));
  perception::ExtractionConfig ex;
  ex.cell_m = c.perception.cell_m;
  m.extractor = std::make_unique<perception::ObjectExtractor>(m.map.get(), ex);
  m.control.lidar_range_m = c.perception.range_m;
  m.control.relevance.horizon_s = c.cooperation.relevance_horizon_s;
  m.control.relevance.time_slack_s = c.cooperation.relevance_slack_s;
  m.control.parked_trajectory_s = c.cooperation.parked_trajectory_s;

  for (std::size_t k = 0; k < plan.actors.size(); ++k) {
    AC_TRY(m.fleet.add_actor(k, plan.actors[k].id));
    m.tenure.push_back(m.joins++);
    if (plan.actors[k].role == Role::kEgo) m.ego_sensor = SensorSlot{static_cast<int>(k)};
    if (plan.actors[k].role == Role::kCollider) m.collider_sensor = SensorSlot{static_cast<int>(k)};
  }

  // Ego and collider plan and drive; parked actors stay put.
  for (std::size_t k = 0; k < plan.actors.size(); ++k) {
    const ActorPlan& a = plan.actors[k];
    if (a.speed_mps <= 0) continue;
    const scenarios::ActorSpec* spec = sc.find_actor(a.id);
    const scenarios::VTypeSpec* vt = sc.find_vtype(a.vtype);
    VehicleState init;
    init.id = VehicleId{static_cast<int>(k)};
    init.name = a.id;
    init.role = a.role;
    init.vtype = a.vtype;
    init.length_m = vt->length_m;
    init.width_m = vt->width_m;
    init.height_m = vt->height_m;
    init.pose = a.path.pose_at(a.start_s_m);
    init.speed_mps = a.speed_mps;
    const planner::AgentParams ap = agent_params(c, *spec, *vt, a.speed_mps);
    // Past the scenario lanes' end the route is done: the planner stops there.
    auto agent = planner::Agent::create(net, spec->lanes, init, ap);
    if (!agent) return Error{sc.file.string() + ": actor " + a.id + ": planner: " + agent.error().message};
    if (a.role == Role::kEgo) {
      // The last moment to brake (chapter 4, reaction time): the unreacting ego reaches the conflict
      // point at ego_conflict_time_s at constant speed v, and a stop at the braking limit b takes
      // v^2 / 2b metres, i.e. it must begin v / 2b seconds earlier.
      const double brake_lead_s = a.speed_mps / (2 * ap.controller.max_brake_mps2);
      m.awareness.set_last_brake_time(Time::from_seconds(plan.ego_conflict_time_s - brake_lead_s));
      m.ego_agent = m.agents.size();
    }
    m.agents.push_back(AgentSlot{k, SensorSlot{static_cast<int>(k)}, std::move(*agent)});
  }

  // Radio: one node per equipped vehicle, plus the RSU.
  radio::MediumConfig mc;
  mc.model = c.radio.pathloss;
  mc.state_source = c.radio.link_state;
  mc.environment = mc.model == radio::PathLossModel::kTr37885Highway ? radio::LosEnvironment::kHighway : radio::LosEnvironment::kUrban;
  mc.shadowing = c.radio.shadowing;
  mc.rayleigh_fading = c.radio.fading;
  mc.seed = c.run.seed;
  m.medium = std::make_unique<radio::Medium>(m.fleet.node_count(), mc);
  DataPlaneConfig dc{c.radio.mac, c.radio.rate_bps, c.radio.tx_power_dbm, c.radio.bandwidth_hz, c.run.decision_interval};
  m.data_plane = std::make_unique<DataPlane>(dc, *per, m.medium->n_nodes(), c.run.seed);
  AC_TRY(place_rsu(m, net, plan));
  return std::unique_ptr<Cooperation>(new Cooperation(std::move(impl)));
}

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
  for (SensorSlot s : changes.released) m.rsu_state.forget(s);
  for (SensorSlot s : changes.reused) {
    m.medium->reset_node(m.fleet.node_of(s).value);
    m.data_plane->reset_node(m.fleet.node_of(s).value);
  }
  m.medium->resize(changes.nodes);
  m.data_plane->resize(changes.nodes);
  std::vector<SensorSlot> joined = changes.reused;
  for (std::size_t k = before; k < m.fleet.size(); ++k) joined.push_back(SensorSlot{static_cast<int>(k)});
  m.tenure.resize(m.fleet.size());
  for (SensorSlot s : joined) m.tenure[static_cast<std::size_t>(s.value)] = m.joins++;
  // The actors' frames start with the first decision interval.
  if (m.last_decision.ns < 0)
    for (std::size_t k = 0; k < m.fleet.actor_slots(); ++k) joined.push_back(SensorSlot{static_cast<int>(k)});
  std::sort(joined.begin(), joined.end());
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

bool Cooperation::sense(SensorSlot slot, const WorldSnapshot& world) {
  Impl& m = *impl_;
  FleetVehicle& v = m.fleet[slot];
  const VehicleState* self = world.find(v.id);
  if (!v.present || !self) return false;
  if (m.scene_time != world.time) {
    AC_CHECK(m.scene->update(world).ok());
    m.scene_time = world.time;
  }
  sim::sense(v, *self, world.time, SensingContext{*m.scene, *m.extractor, m.tracker, m.steady});
  return true;
}

void Cooperation::Impl::update_antennas() {
  std::vector<Eigen::Vector3d> antennas(static_cast<std::size_t>(medium->n_nodes()), Eigen::Vector3d(1e6, 1e6, 0));
  for (std::size_t k = 0; k < fleet.size(); ++k) {
    const FleetVehicle& v = fleet.vehicles()[k];
    if (v.present) antennas[static_cast<std::size_t>(fleet.node_of(SensorSlot{static_cast<int>(k)}).value)] = v.lidar.sensor_pose(v.state).translation();
  }
  const auto rsu_node = static_cast<std::size_t>(fleet.rsu_node().value);
  antennas[rsu_node] = rsu_is_ego ? antennas[static_cast<std::size_t>(fleet.node_of(ego_sensor).value)]
                                  : Eigen::Vector3d(rsu.x(), rsu.y(), config.cooperation.rsu_height_m);
  medium->update_links(antennas, scene.get());
}

Trajectory Cooperation::Impl::broadcast_of(SensorSlot s, Time now) const {
  for (const auto& a : agents)
    if (a.sensor == s) return intended_trajectory(fleet[s], &a.agent.last_plan().nominal, now, control);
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
    const auto chance = [&m](SensorSlot from, SensorSlot to) { return m.chance(from, to); };
    const auto messages = control_plane(m.fleet, broadcast, now, m.control, chance, m.control_rng);
    AC_TRY(m.share_objects(now, messages));
  } else if (m.config.mode == scenarios::Mode::kOracle) {
    m.oracle(now);
  }
  m.plan_agents(now);
  return ok_status();
}

// RSU -> scheduler -> data plane -> the receivers' inboxes, with the interval's rows and figures.
Status Cooperation::Impl::share_objects(Time now, const std::vector<ControlMessage>& messages) {
  const std::optional<SensorSlot> own = rsu_is_ego ? std::optional<SensorSlot>(ego_sensor) : std::nullopt;
  hear_object_maps(rsu_state, fleet, messages, own,
                   [this](SensorSlot s) { return delivery_probability(fleet.node_of(s), fleet.rsu_node()); }, control_rng);
  const Eigen::Vector2d rsu_pos = rsu_is_ego ? fleet[ego_sensor].state.pose.position() : rsu;
  const RsuConfig rc{config.radio.domain_radius_m, config.radio.guard_speed_mps * config.run.decision_interval.seconds()};
  AC_ASSIGN_OR_RETURN(auto frames, scheduler::make_frames(config.radio.rate_bps, config.run.decision_interval, config.radio.frames));
  const DomainProblem dp = scheduling_problem(rsu_state, fleet, rsu_pos, rc,
                                              [this](SensorSlot a, SensorSlot b) { return chance(a, b); }, std::move(frames));
  const scheduler::SchedulingProblem& problem = dp.problem;
  const std::uint64_t interval = intervals++;
  if (problem.objects.empty()) return ok_status();
  for (const auto& o : problem.objects)
    for (const auto& in : o.interests) stats.requested_reward += in.reward;
  scheduler::SchedulerOptions opt;
  opt.seed = RngStream(config.run.seed, "scheduler", interval).next_u64();
  AC_ASSIGN_OR_RETURN(const scheduler::Schedule schedule, scheduler::run_scheduler(config.cooperation.scheduler, problem, opt));

  // The schedule goes out over the lossy channel: a vehicle that misses it does not transmit.
  std::vector<bool> sends(dp.domain.size(), false);
  std::vector<int> owner_node(dp.domain.size());
  for (std::size_t d = 0; d < dp.domain.size(); ++d) {
    owner_node[d] = fleet.node_of(dp.domain[d]).value;
    sends[d] = dp.domain[d] == own || control_rng.bernoulli(delivery_probability(fleet.rsu_node(), fleet.node_of(dp.domain[d])));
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
  const std::vector<Packet> packets = packets_of(problem, schedule, owner_node, sends);
  AC_ASSIGN_OR_RETURN(const std::vector<Reception> receptions, data_plane->transmit(*medium, packets, problem));
  for (const Reception& r : receptions) {
    const std::optional<SensorSlot> receiver = fleet.slot_of(RadioNode{r.receiver_node});
    if (!receiver) continue;
    const auto& obj = problem.objects[static_cast<std::size_t>(packets[static_cast<std::size_t>(r.packet)].object)];
    double y = 0;
    for (const auto& in : obj.interests)
      if (dp.domain[static_cast<std::size_t>(in.receiver)] == *receiver) y = in.reward;
    if (y <= 0) continue;  // log the receivers the object was scheduled for
    const SensorSlot sender = dp.domain[static_cast<std::size_t>(obj.owner)];
    results::DeliveryRow d{now.seconds(), fleet[sender].name, fleet[*receiver].name, obj.id.value, obj.size_bytes, r.delivered, {}};
    if (d.delivered) {
      d.latency_ms = r.end.seconds() * 1e3;
      stats.delivered += 1;
      stats.delivered_reward += y;
      stats.latency_ms_sum += *d.latency_ms;
      // The receiver gets the sender's latest cloud of that track, in the sender's frame, with its capture time.
      const FleetVehicle& s = fleet[sender];
      for (const auto& tr : s.tracks)
        if (tr.id.value == obj.id.value)
          fleet[*receiver].inbox[{sender.value, tr.id.value}] = perception::make_shared(tr, s.id, s.sensor_pose, s.captured);
    }
    delivery_rows.push_back(std::move(d));
  }
  return ok_status();
}

void Cooperation::Impl::oracle(Time now) {
  // Every object relevant to the ego, from every other vehicle, delivered at once.
  FleetVehicle& ego = fleet[ego_sensor];
  const Trajectory te = broadcast_of(ego_sensor, now);
  for (std::size_t i = 0; i < fleet.size(); ++i) {
    const FleetVehicle& v = fleet.vehicles()[i];
    if (SensorSlot{static_cast<int>(i)} == ego_sensor || !v.present) continue;
    for (const auto& tr : v.tracks) {
      if (tr.truth_vehicle == ego.id) continue;
      if (!perception::relevance(te, ego.state.length_m, ego.state.width_m, tr, now, control.relevance).can_collide) continue;
      ego.inbox[{static_cast<int>(i), tr.id.value}] = perception::make_shared(tr, v.id, v.sensor_pose, v.captured);
    }
  }
}

void Cooperation::Impl::plan_agents(Time now) {
  for (std::size_t k = 0; k < agents.size(); ++k) {
    AgentSlot& a = agents[k];
    FleetVehicle& self = fleet[a.sensor];
    const bool is_ego = ego_agent && k == *ego_agent;
    PlannerInput in = is_ego && fuses() ? fused_input(self, fleet, now, config.cooperation.inbox_lifetime,
                                                      perception::FusionConfig{config.cooperation.duplicate_gate_m})
                                        : own_input(self);
    if (is_ego) {
      const ColliderSeen seen = collider_seen(in, fleet[collider_sensor].id);
      awareness.observe(now, seen.own, seen.shared);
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
  if (m.ego_agent) m.awareness.fill(r);
  m.stats.fill(r, m.sharing());
  schedules = m.schedule_rows;
  deliveries = m.delivery_rows;
}

CooperationFrame Cooperation::frame() const {
  const Impl& m = *impl_;
  CooperationFrame f;
  f.time = m.last_decision;
  for (std::size_t k = 0; k < m.agents.size(); ++k) {
    const AgentSlot& a = m.agents[k];
    const FleetVehicle& s = m.fleet[a.sensor];
    if (!s.present) continue;
    PlanningAgentView v;
    v.actor = s.name;
    v.role = m.plan->actors[a.actor].role;
    v.sensor = s.sensor_pose.translation().head<2>();
    v.visible_area = perception::visible_area(s.cloud, m.config.perception.range_m);
    for (const auto& w : a.agent.trajectory().waypoints) v.planned_path.push_back(w.pose.position());
    for (const auto& t : s.tracks) v.own_tracks.push_back(t.box);
    v.fuses_shared = m.ego_agent && k == *m.ego_agent && m.fuses();
    if (v.fuses_shared)
      for (const auto& [key, obj] : s.inbox) {
        const auto world = perception::transform_points(obj.points_sender, obj.sender_pose, Eigen::Isometry3d::Identity());
        if (world.empty()) continue;
        v.received.push_back({perception::fit_box(world), m.fleet[SensorSlot{key.first}].name, (f.time - obj.capture_time).seconds()});
      }
    f.agents.push_back(std::move(v));
  }
  return f;
}

}  // namespace autocast::sim
