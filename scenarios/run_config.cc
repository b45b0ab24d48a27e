#include "scenarios/run_config.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>
#include <thread>

#include "scenarios/params.h"

namespace autocast::scenarios {

namespace {

bool parse_number(std::string_view t, double& out) {
  while (!t.empty() && t.front() == ' ') t.remove_prefix(1);
  while (!t.empty() && t.back() == ' ') t.remove_suffix(1);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), out);
  return !t.empty() && ec == std::errc() && end == t.data() + t.size() && std::isfinite(out);
}

// rsu: a keyword, or ';'-separated items: geo:LAT,LON | X,Y | a junction id (anything without a comma).
Status parse_rsu(const std::string& s, const std::string& where, CooperationConfig& co) {
  const std::string head = where + ": rsu = '" + s + "': ";
  if (s == "auto") co.rsu = RsuPlacement::kAuto;
  else if (s == "junction") co.rsu = RsuPlacement::kJunction;
  else if (s == "cluster_head") co.rsu = RsuPlacement::kClusterHead;
  else if (s == "none") co.rsu = RsuPlacement::kNone;
  else {
    co.rsu = RsuPlacement::kList;
    for (std::size_t from = 0; from <= s.size();) {
      const std::size_t end = std::min(s.find(';', from), s.size());
      std::string item = s.substr(from, end - from);
      while (!item.empty() && item.front() == ' ') item.erase(item.begin());
      while (!item.empty() && item.back() == ' ') item.pop_back();
      from = end + 1;
      if (item.empty()) {
        if (end == s.size() && !co.rsu_list.empty()) break;  // a trailing ';'
        return Error{head + "empty item; expected auto, junction, cluster_head, none, or items separated by ';' "
                            "(a junction id, x,y in metres, geo:LAT,LON in degrees)"};
      }
      RsuItem it;
      it.text = item;
      const bool geo = item.rfind("geo:", 0) == 0;
      const std::string body = geo ? item.substr(4) : item;
      const auto comma = body.find(',');
      if (comma == std::string::npos && !geo) {
        it.kind = RsuItem::Kind::kJunction;
        it.junction = item;
      } else {
        it.kind = geo ? RsuItem::Kind::kGeo : RsuItem::Kind::kMap;
        const bool two = comma != std::string::npos && body.find(',', comma + 1) == std::string::npos;
        if (!two || !parse_number(std::string_view(body).substr(0, comma), it.a) || !parse_number(std::string_view(body).substr(comma + 1), it.b))
          return Error{head + "item '" + item + "': " +
                       (geo ? "expected geo:LAT,LON in degrees (e.g. geo:48.137,11.575)" : "expected x,y map coordinates in metres (e.g. 120.5,80)")};
        if (geo && (std::abs(it.a) > 90 || std::abs(it.b) > 180))
          return Error{head + "item '" + item + "': expected a latitude in [-90, 90] and a longitude in [-180, 180]"};
      }
      co.rsu_list.push_back(std::move(it));
    }
  }
  return ok_status();
}

radio::LinkStateSource parse_link_state(const std::string& s) {
  if (s == "geometry") return radio::LinkStateSource::kGeometry;
  if (s == "probability") return radio::LinkStateSource::kProbability;
  AC_CHECK_MSG(s == "los", "radio.link_state " + s);
  return radio::LinkStateSource::kAlwaysLos;
}

}  // namespace

Expected<RunConfig> resolve_config(const Params& p, const std::string& where) {
  RunConfig c;
  c.mode = p.get_string("mode");  // the schema's choices: none or a registered mode

  c.run.seed = static_cast<std::uint64_t>(p.get_int("seed"));
  c.run.timeout = Time::from_seconds(p.get_double("timeout_s"));
  c.run.traffic_step = Time::from_ms(p.get_int("step_ms"));
  c.run.decision_interval = Time::from_ms(p.get_int("interval_ms"));
  if (c.run.decision_interval.ns % c.run.traffic_step.ns != 0)
    return Error{where + ": step_ms = " + std::to_string(p.get_int("step_ms")) + ": expected a divisor of " +
                 std::to_string(p.get_int("interval_ms")) + " (interval_ms)"};

  c.actors.collider_speed_kmh = p.get_double("collider_speed_kmh");
  c.actors.ego_speed_kmh = p.get_double("ego_speed_kmh");
  c.actors.delta_s = p.get_double("delta_s");
  c.actors.ego_lead_s = p.get_double("ego_lead_s");
  c.actors.overtake_clearance_m = p.get_double("overtake.clearance_m");
  c.actors.overtake_ramp_s = p.get_double("overtake.ramp_s");
  c.actors.overtake_min_ramp_m = p.get_double("overtake.min_ramp_m");
  c.actors.sync_gain = p.get_double("sync.gain");
  c.actors.sync_hold_m = p.get_double("sync.hold_m");
  c.actors.sync_ego_floor_ratio = p.get_double("sync.ego_floor_ratio");
  c.actors.sync_max_speed_ratio = p.get_double("sync.max_speed_ratio");

  c.outcome.near_miss_m = p.get_double("near_miss_m");
  c.outcome.deadlock_s = p.get_double("deadlock_s");
  c.outcome.ttc_s = p.get_double("outcome.ttc_s");
  c.outcome.pet_s = p.get_double("outcome.pet_s");
  c.outcome.block_ahead_m = p.get_double("outcome.block_ahead_m");
  c.outcome.settle_after_crash_s = p.get_double("outcome.settle_after_crash_s");
  c.outcome.clear_past_conflict_m = p.get_double("outcome.clear_past_conflict_m");
  c.outcome.route_end_margin_m = p.get_double("outcome.route_end_margin_m");

  c.background.enabled = p.get_bool("background");
  c.background.veh_per_h = p.get_double("background_veh_per_h");
  c.background.min_gap_m = p.get_double("background_min_gap_m");
  c.background.count = static_cast<int>(p.get_int("background_count"));
  c.execution.threads = static_cast<int>(p.get_int("threads"));
  if (c.execution.threads == 0) c.execution.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  c.equip.penetration = p.get_double("penetration");
  c.equip.awareness_radius_m = p.get_double("awareness.radius_m");
  c.equip.ego = p.get_string("ego");
  if (const std::string& list = p.get_string("equipped_types"); !list.empty())
    for (std::size_t from = 0;;) {
      const std::size_t comma = std::min(list.find(',', from), list.size());
      if (comma == from) return Error{where + ": equipped_types = '" + list + "': expected vType ids or vClasses separated by commas"};
      c.equip.types.push_back(list.substr(from, comma - from));
      if (comma == list.size()) break;
      from = comma + 1;
    }

  c.buildings.types.clear();
  if (const std::string& list = p.get_string("buildings.types"); !list.empty())
    for (std::size_t from = 0;;) {
      const std::size_t comma = std::min(list.find(',', from), list.size());
      if (comma == from)
        return Error{where + ": buildings.types = '" + list + "': expected SUMO polygon type prefixes separated by commas (e.g. building,amenity.parking)"};
      std::string type = list.substr(from, comma - from);
      type.erase(0, type.find_first_not_of(' '));
      type.erase(type.find_last_not_of(' ') + 1);
      if (type.empty())
        return Error{where + ": buildings.types = '" + list + "': expected SUMO polygon type prefixes separated by commas (e.g. building,amenity.parking)"};
      c.buildings.types.push_back(std::move(type));
      if (comma == list.size()) break;
      from = comma + 1;
    }
  c.buildings.default_height_m = p.get_double("buildings.default_height_m");
  c.buildings.level_height_m = p.get_double("buildings.level_height_m");

  PerceptionConfig& pc = c.perception;
  pc.lidar_model = p.get_string("lidar.model");
  pc.azimuth_deg = p.get_double("lidar.azimuth_deg");
  pc.range_m = p.get_double("lidar.range_m");
  pc.mount_m = p.get_double("lidar.mount_m");
  pc.rotation_hz = p.get_double("lidar.rotation_hz");
  pc.range_noise_m = p.get_double("lidar.noise_m");
  pc.dropout = p.get_double("lidar.dropout");
  pc.phase = p.get_string("lidar.phase") == "random" ? LidarPhase::kRandom : LidarPhase::kAligned;
  pc.cell_m = p.get_double("perception.cell_m");
  pc.extent_m = p.get_double("perception.extent_m");
  pc.drivable_cell_m = p.get_double("perception.drivable_cell_m");
  pc.drivable_margin_m = p.get_double("perception.drivable_margin_m");
  pc.steady_min_hits = static_cast<int>(p.get_int("perception.steady_min_hits"));
  pc.steady_sigma_ratio = p.get_double("perception.steady_sigma_ratio");
  pc.steady_covered_ratio = p.get_double("perception.steady_covered_ratio");

  CooperationConfig& co = c.cooperation;
  co.relevance_horizon_s = p.get_double("relevance_horizon_s");
  co.relevance_slack_s = p.get_double("relevance_slack_s");
  co.parked_trajectory_s = p.get_double("cooperation.parked_trajectory_s");
  co.inbox_lifetime = Time::from_seconds(p.get_double("fusion.inbox_lifetime_s"));
  co.duplicate_gate_m = p.get_double("fusion.duplicate_gate_m");
  co.scheduler = p.get_string("scheduler");  // one of the registered names: the schema checked it
  AC_TRY(parse_rsu(p.get_string("rsu"), where, co));
  co.rsu_height_m = p.get_double("rsu.height_m");
  co.rsu_max_offset_m = p.get_double("rsu.max_offset_m");

  RadioConfig& r = c.radio;
  r.rate_bps = p.get_double("radio.rate_mbps") * 1e6;
  r.frames = static_cast<int>(p.get_int("radio.frames"));
  r.tx_power_dbm = p.get_double("radio.tx_power_dbm");
  r.bandwidth_hz = p.get_double("radio.bandwidth_mhz") * 1e6;
  AC_ASSIGN_OR_RETURN(r.pathloss, radio::parse_pathloss_model(p.get_string("radio.pathloss")));
  r.link_state = parse_link_state(p.get_string("radio.link_state"));
  r.shadowing = p.get_bool("radio.shadowing");
  r.fading = p.get_bool("radio.fading");
  r.mac = p.get_string("radio.mac");  // one of the registered names: the schema checked it
  r.mcs = static_cast<int>(p.get_int("radio.mcs"));
  r.per_model = p.get_string("radio.per_model");
  r.domain_radius_m = p.get_double("radio.domain_radius_m");
  r.guard_speed_mps = p.get_double("radio.guard_speed_mps");
  co.cluster_cell_m = p.get_double("cluster.cell_m") > 0 ? p.get_double("cluster.cell_m") : 2 * r.domain_radius_m;

  PlannerConfig& pl = c.planner;
  pl.moving_speed_mps = p.get_double("planner.moving_speed_mps");
  pl.clearance_m = p.get_double("planner.clearance_m");
  pl.horizon_s = p.get_double("planner.horizon_s");
  pl.time_margin_s = p.get_double("planner.time_margin_s");
  pl.conflict_hold_s = p.get_double("planner.conflict_hold_s");
  pl.stop_margin_m = p.get_double("planner.stop_margin_m");
  pl.stop_decel_mps2 = p.get_double("planner.stop_decel_mps2");
  pl.max_brake_mps2 = p.get_double("planner.max_brake_mps2");
  pl.road_overhang_m = p.get_double("planner.road_overhang_m");
  pl.crawl_speed_mps = p.get_double("planner.crawl_speed_mps");
  pl.lane_change_s = p.get_double("planner.lane_change_s");
  pl.lane_change_drift_mps = p.get_double("planner.lane_change_drift_mps");
  pl.use_trajectories = p.get_bool("planner.use_trajectories");

  FaultConfig& f = c.fault;
  f.control_loss = p.get_double("fault.control_loss");
  f.schedule_loss = p.get_double("fault.schedule_loss");
  if (const std::string& w = p.get_string("fault.rsu_down_s"); !w.empty()) {
    const auto colon = w.find(':');
    double from = 0, to = 0;
    const auto number = [](const std::string& t, double& out) {
      auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), out);
      return ec == std::errc() && end == t.data() + t.size() && std::isfinite(out);
    };
    if (colon == std::string::npos || !number(w.substr(0, colon), from) || !number(w.substr(colon + 1), to) || from < 0 ||
        to <= from)
      return Error{where + ": fault.rsu_down_s = '" + w + "': expected FROM:TO in seconds with 0 <= FROM < TO (e.g. 2:5)"};
    f.rsu_down_from = Time::from_seconds(from);
    f.rsu_down_to = Time::from_seconds(to);
  }
  f.lidar_failure = p.get_double("fault.lidar_failure");
  f.pose_sigma_m = p.get_double("fault.pose_sigma_m");
  f.yaw_sigma_deg = p.get_double("fault.yaw_sigma_deg");

  AttackConfig& at = c.attack;
  const std::string& kind = p.get_string("attack.kind");
  at.kind = kind == "phantom" ? AttackKind::kPhantom : kind == "withhold" ? AttackKind::kWithhold
          : kind == "shift"   ? AttackKind::kShift   : AttackKind::kNone;
  if (const std::string& list = p.get_string("attack.sender"); !list.empty())
    for (std::size_t from = 0;;) {
      const std::size_t comma = std::min(list.find(',', from), list.size());
      if (comma == from) return Error{where + ": attack.sender = '" + list + "': expected actor ids separated by commas"};
      at.senders.push_back(list.substr(from, comma - from));
      if (comma == list.size()) break;
      from = comma + 1;
    }
  at.share = p.get_double("attack.share");
  at.target_all = p.get_string("attack.target") == "all";
  at.shift_m = p.get_double("attack.shift_m");
  at.phantoms = static_cast<int>(p.get_int("attack.phantoms"));
  at.phantom_ahead_m = p.get_double("attack.phantom_ahead_m");
  at.phantom_spacing_m = p.get_double("attack.phantom_spacing_m");
  at.phantom_length_m = p.get_double("attack.phantom_length_m");
  at.phantom_width_m = p.get_double("attack.phantom_width_m");
  at.phantom_height_m = p.get_double("attack.phantom_height_m");
  CpmConfig& cpm = c.cpm;
  cpm.mac = p.get_string("cpm.mac");
  cpm.check_ms = p.get_double("cpm.check_ms");
  cpm.position_m = p.get_double("cpm.position_m");
  cpm.speed_mps = p.get_double("cpm.speed_mps");
  cpm.heading_deg = p.get_double("cpm.heading_deg");
  cpm.max_gap_ms = p.get_double("cpm.max_gap_ms");
  cpm.person_max_gap_ms = p.get_double("cpm.person_max_gap_ms");
  cpm.sensor_info_ms = p.get_double("cpm.sensor_info_ms");
  cpm.mtu_bytes = static_cast<int>(p.get_int("cpm.mtu_bytes"));
  cpm.overhead_bytes = static_cast<int>(p.get_int("cpm.overhead_bytes"));

  DefenseConfig& d = c.defense;
  d.plausibility = p.get_bool("defense.plausibility");
  d.support_m = p.get_double("defense.support_m");
  d.witnesses = static_cast<int>(p.get_int("defense.witnesses"));
  d.around_m = p.get_double("defense.around_m");
  d.free_rays = static_cast<int>(p.get_int("defense.free_rays"));
  d.ground_clear_m = p.get_double("defense.ground_clear_m");
  return c;
}

}  // namespace autocast::scenarios
