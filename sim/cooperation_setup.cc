#include <algorithm>

#include "perception/fusion.h"
#include "perception/visible_area.h"
#include "sim/cooperation_impl.h"

namespace autocast::sim {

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
  ap.planner.search.allow_oncoming = !spec.keep_lane;
  ap.planner.predict_along_lanes = spec.keep_lane;
  ap.planner.speed.target_speed_mps = speed_mps;
  ap.planner.sensor_range_m = c.perception.range_m;  // a moving grid window reaches this far round the route
  ap.planner.conflict.moving_speed_mps = c.planner.moving_speed_mps;
  ap.planner.obstacles.moving_speed_mps = c.planner.moving_speed_mps;
  ap.planner.obstacles.clearance_m = c.planner.clearance_m;
  ap.planner.obstacles.ego_half_width_m = vt.width_m / 2;
  ap.planner.road_overhang_m = c.planner.road_overhang_m;
  ap.planner.crawl_speed_mps = c.planner.crawl_speed_mps;
  ap.planner.lane_change_s = c.planner.lane_change_s;
  ap.planner.lane_change_drift_mps = c.planner.lane_change_drift_mps;
  ap.planner.conflict.time_margin_s = c.planner.time_margin_s;
  // Predict others as far ahead as relevance looks (the chapter's 8 s horizon), so a fast collider
  // is a conflict before the ego reaches the junction, not once it is in it.
  ap.planner.conflict.horizon_s = c.planner.horizon_s;
  ap.planner.conflict_hold_s = c.planner.conflict_hold_s;
  ap.planner.stop_margin_m = c.planner.stop_margin_m;
  // A yielding car keeps the near-miss distance from the crossing path, its whole body (planner.h).
  ap.planner.yield_clearance_m = c.outcome.near_miss_m;
  ap.planner.speed.stop_decel_mps2 = c.planner.stop_decel_mps2;
  ap.controller.max_brake_mps2 = c.planner.max_brake_mps2;
  return ap;
}

// A user's SUMO configuration has no conflict point: one RSU at each traffic-light junction (where
// operators put roadside units first), or one at the network's centre when it has none; rsu = none
// places none, and a list (resolved on the network by scenarios/rsu_sites.h) places them there.
Status place_sumocfg_rsus(Cooperation::Impl& m, const RoadNetwork& net, const scenarios::Scenario& sc) {
  const auto placement = m.config.cooperation.rsu;
  if (placement == scenarios::RsuPlacement::kClusterHead)
    return Error{"--set rsu = cluster_head: a --sumocfg run has no ego to be cluster head (use auto or junction)"};
  if (placement == scenarios::RsuPlacement::kNone) return ok_status();
  if (placement == scenarios::RsuPlacement::kList) {
    for (const scenarios::RsuSite& site : sc.rsu_sites) {
      Eigen::Vector2d at(site.x_m, site.y_m);
      for (const auto& j : net.junctions)  // SUMO's own position of the junction, as rsu=auto uses
        if (!site.junction.empty() && j.id == site.junction) at = j.center;
      m.rsu.rsus.push_back(at);
    }
    return ok_status();
  }
  for (const auto& j : net.junctions)
    if (j.traffic_light && !j.id.empty() && j.id[0] != ':') m.rsu.rsus.push_back(j.center);
  if (m.rsu.rsus.empty()) {
    if (placement == scenarios::RsuPlacement::kJunction)
      return Error{"--set rsu = junction: the network has no traffic-light junction"};
    m.rsu.rsus.push_back((net.min_xy + net.max_xy) / 2);
  }
  return ok_status();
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
  m.rsu.rsu_is_ego = placement == scenarios::RsuPlacement::kClusterHead || (placement == scenarios::RsuPlacement::kAuto && !junction_ok);
  if (!m.rsu.rsu_is_ego) m.rsu.rsus.push_back(nearest->center);
  return ok_status();
}

}  // namespace

Expected<std::unique_ptr<Cooperation>> Cooperation::create(const scenarios::Scenario& sc, const RoadNetwork& net,
                                                           const ScenarioPlan& plan) {
  AC_ASSIGN_OR_RETURN(const ModeEntry* mode, find_mode(sc.config.mode));
  std::unique_ptr<CooperationMode> made = mode->make(sc.config, plan);
  // A mode may send on a MAC of its own (mode cpm: cpm.mac); the data plane, its receiver and the
  // figures' busy threshold follow it.
  scenarios::RunConfig with_mac = sc.config;
  if (auto mac = made->data_plane_mac()) with_mac.radio.mac = *mac;
  const scenarios::RunConfig& c = with_mac;
  // radio.per_model = auto: csma decodes with the validated 802.11p receiver, tdma and sps with radio.mcs's curve.
  auto per = radio::data_plane_per(c.radio.per_model, c.radio.mac, c.radio.mcs, c.radio.rate_bps, c.radio.bandwidth_hz);
  if (!per) return per.error();
  const Time period = Time::from_seconds(1.0 / c.perception.rotation_hz);
  auto impl = std::make_unique<Impl>(c, lidar_config(c.perception), period, *per);
  Impl& m = *impl;
  m.plan = &plan;
  AC_ASSIGN_OR_RETURN(m.schedule_with, scheduler::find_scheduler(c.cooperation.scheduler));
  m.mode = std::move(made);
  m.control_rng = RngStream(c.run.seed, "control_plane");
  m.sensing.steady = {c.perception.steady_min_hits, c.perception.steady_sigma_ratio, c.perception.steady_covered_ratio};
  perception::SceneConfig scene_config;
  scene_config.build_threads = c.execution.threads;
  AC_ASSIGN_OR_RETURN(m.sensing.scene, perception::Scene::build(net, scene_config));
  AC_ASSIGN_OR_RETURN(perception::DrivableMap dmap,
                      perception::DrivableMap::build(net, c.perception.drivable_cell_m, c.perception.drivable_margin_m));
  m.sensing.map = std::make_unique<perception::DrivableMap>(std::move(dmap));
  perception::ExtractionConfig ex;
  ex.cell_m = c.perception.cell_m;
  // Objects are extracted as far as the LiDAR reaches (a +-70 m map dropped an oncoming car the truck
  // saw 70-100 m away: awareness began 2-3 s later at 30-40 km/h).
  AC_ASSIGN_OR_RETURN(const perception::BeamTable beams, perception::beam_table(lidar_config(c.perception)));
  ex.half_extent_m = c.perception.extent_m > 0 ? c.perception.extent_m : c.perception.range_m > 0 ? c.perception.range_m : beams.max_range_m;
  AC_ASSIGN_OR_RETURN(const double azimuth_step, perception::azimuth_step_deg(lidar_config(c.perception)));
  ex.min_azimuth_span_deg = azimuth_step / 2;  // one column spans none, two span a step
  m.sensing.extractor = std::make_unique<perception::ObjectExtractor>(m.sensing.map.get(), ex);
  m.control.lidar_range_m = c.perception.range_m;
  m.control.relevance.horizon_s = c.cooperation.relevance_horizon_s;
  m.control.relevance.time_slack_s = c.cooperation.relevance_slack_s;
  m.control.parked_trajectory_s = c.cooperation.parked_trajectory_s;

  bool collider_found = false;  // the first collider of a stream is "the" collider
  for (std::size_t k = 0; k < plan.actors.size(); ++k) {
    AC_TRY(m.fleet.add_actor(k, plan.actors[k].id));
    m.tenure.push_back(m.joins++);
    if (plan.actors[k].role == Role::kEgo) m.ego_sensor = SensorSlot{static_cast<int>(k)};
    if (plan.actors[k].role == Role::kCollider && !collider_found) {
      m.collider_sensor = SensorSlot{static_cast<int>(k)};
      collider_found = true;
    }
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
      // The last moment to brake (chapter 4, reaction time): the unreacting ego's body enters the
      // collider's path at ego_entry_time_s at constant speed v (a stop after that, in the oncoming
      // lane or across the collider's lane, no longer avoids the crash), and a stop at the braking
      // limit b takes v^2 / 2b metres, i.e. it must begin v / 2b seconds earlier.
      const double brake_lead_s = a.speed_mps / (2 * ap.controller.max_brake_mps2);
      m.awareness.set_last_brake_time(Time::from_seconds(plan.ego_entry_time_s - brake_lead_s));
      m.ego_agent = m.agents.size();
    }
    m.agents.push_back(AgentSlot{k, SensorSlot{static_cast<int>(k)}, std::move(*agent), std::nullopt});
    if (a.sync_ego) m.agents.back().sync = planner::ArrivalSyncState{};
    m.agents.back().enter = a.enter;
  }
  m.sync.gain_mps2_per_s = c.actors.sync_gain;
  m.sync.hold_m = c.actors.sync_hold_m;
  m.sync.max_speed_ratio = c.actors.sync_max_speed_ratio;
  m.sync.brake_mps2 = c.planner.max_brake_mps2;
  m.sync.accel_mps2 = planner::SpeedParams{}.accel_mps2;  // the planner's (the A* agent's 2 m/s^2)

  // RSUs before the radio: each is a node.
  if (!sc.sumocfg.empty()) {
    AC_TRY(place_sumocfg_rsus(m, net, sc));
    if (c.attack.active())
      return Error{"--sumocfg: attack.* needs scenario actors (the ego, occluders); not supported on a SUMO configuration"};
    // Where no RSU serves, vehicles run distributed AutoCast (sim/clusters.h). The built-in
    // scenarios keep their one scheduler (RSU or the ego as cluster head).
    if (m.mode->shares()) {
      const RsuConfig rc = m.rsu_config();
      m.distributed.emplace(DistributedConfig{ClusterConfig{c.cooperation.cluster_cell_m, rc.guard_m}, rc.domain_radius_m + rc.guard_m,
                                              c.run.seed, c.radio.rate_bps, c.run.decision_interval, c.radio.frames});
    }
    m.rsu.states.resize(m.rsu.rsus.size());  // none with rsu = none
  } else {
    AC_TRY(place_rsu(m, net, plan));
    m.rsu.states.resize(std::max<std::size_t>(m.rsu.rsus.size(), 1));  // the cluster head's state when the ego is it
  }
  m.fleet.set_rsu_count(static_cast<int>(m.rsu.states.size()));
  m.fleet.set_equip_policy(EquipPolicy{c.equip.penetration, c.equip.types});

  // Radio: one node per equipped vehicle, plus the RSUs.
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
  AC_TRY(m.misbehaviour.set_senders(plan, sc.file.string()));
  return std::unique_ptr<Cooperation>(new Cooperation(std::move(impl)));
}

Status Cooperation::add_ego(const RoadNetwork& net, const std::vector<std::string>& route_lanes, const VehicleState& now,
                            double target_speed_mps) {
  Impl& m = *impl_;
  AC_CHECK_MSG(!m.ego_agent && !m.plan->actors.empty() && m.plan->actors.front().role == Role::kEgo, "add_ego: no reserved ego");
  scenarios::ActorSpec spec;  // avoid everything, keep its lanes (it drives among SUMO's traffic)
  spec.avoid = true;
  spec.keep_lane = true;
  scenarios::VTypeSpec vt;
  vt.length_m = now.length_m;
  vt.width_m = now.width_m;
  vt.height_m = now.height_m;
  auto agent = planner::Agent::create(net, route_lanes, now, agent_params(m.config, spec, vt, target_speed_mps));
  if (!agent) return Error{"ego = " + now.name + ": planner: " + agent.error().message};
  m.ego_agent = m.agents.size();
  m.agents.push_back(AgentSlot{0, m.ego_sensor, std::move(*agent), std::nullopt});
  m.equipped.insert(now.name);  // whatever penetration and equipped_types say
  return ok_status();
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
    v.fuses_shared = m.ego_agent && k == *m.ego_agent && m.mode->fuses();
    if (v.fuses_shared)
      for (const auto& [key, obj] : s.inbox) {
        const auto world = perception::transform_points(obj.points_sender, obj.sender_pose, Eigen::Isometry3d::Identity());
        if (world.empty()) continue;
        v.received.push_back({perception::fit_box(world), m.fleet[SensorSlot{key.first}].name, (f.time - obj.capture_time).seconds(),
                              m.misbehaviour.rejected(obj.sender, obj.source_id)});
      }
    f.agents.push_back(std::move(v));
  }
  return f;
}

std::vector<Eigen::Vector2d> Cooperation::rsu_positions() const { return impl_->rsu.rsus; }

std::vector<RegionRecord> Cooperation::regions() const {
  return impl_->distributed ? impl_->distributed->log() : std::vector<RegionRecord>{};
}

std::vector<std::string> Cooperation::equipped_vehicles() const {
  return std::vector<std::string>(impl_->equipped.begin(), impl_->equipped.end());
}

void Cooperation::measure_lidar_cpu() { impl_->fleet.measure_lidar_cpu(); }
double Cooperation::lidar_cpu_s() const { return impl_->fleet.lidar_cpu_s(); }

}  // namespace autocast::sim
