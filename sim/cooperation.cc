#include "sim/cooperation.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "perception/fusion.h"
#include "perception/lidar.h"
#include "perception/objects.h"
#include "perception/scene.h"
#include "perception/spatial.h"
#include "perception/tracking.h"
#include "perception/visible_area.h"
#include "planner/agent.h"
#include "radio_models/link_budget.h"
#include "radio_models/medium.h"
#include "radio_models/per.h"
#include "radio_models/csma_mac.h"
#include "radio_models/sps_bulk.h"
#include "radio_models/tdma_mac.h"
#include "scheduler/algorithms.h"
#include "scheduler/problem.h"
#include "sim/core/event_queue.h"
#include "sim/core/rng.h"

namespace autocast::sim {
namespace {

constexpr Time kInterval = Time::from_ms(100);  // AutoCast decision interval T_d
// A sender's track of a vehicle that comes out of occlusion is often re-created under a new id, and
// a new track's velocity counts only after a few frames: a received object is kept (and extrapolated
// at constant velocity) long enough to bridge that gap.
constexpr Time kInboxLifetime = Time::from_ms(1500);
constexpr int kControlBytes = 300;               // trajectory (compressed waypoints) + object map

enum class Mode { kSingle, kAutocast, kOracle };
enum class Mac { kTdma, kCsma, kSps };

struct Sensor {
  std::size_t actor = 0;
  VehicleId id;
  std::string name;
  perception::Lidar lidar;
  perception::TrackerState tracker;
  std::vector<perception::Track> tracks;
  perception::PointCloud cloud;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  VehicleState state;
  bool present = false;
  bool background = false;  // a SUMO-driven background vehicle (senses and shares; never plans)
  // Control plane: what this vehicle last heard of every other vehicle's trajectory (index = sensor).
  std::vector<std::optional<Trajectory>> heard;
  // Data plane: received objects keyed by (sender, sender's track id).
  std::map<std::pair<int, int>, perception::SharedObject> inbox;
  // Where and when each live track was first seen (track id), for the motion-consistency check.
  std::map<int, std::pair<Time, Eigen::Vector2d>> first_seen;
};

struct AgentSlot {
  std::size_t actor = 0;
  std::size_t sensor = 0;  // its own sensor
  planner::Agent agent;
};

// One object-map entry as the RSU last received it.
struct MapEntry {
  int owner = 0;                 // sensor index
  int track = 0;                 // the owner's track id
  std::int64_t bytes = 0;
  std::vector<std::pair<int, double>> rewards;  // (receiver sensor, y = (1 - v) * r)
};

// v(i,k),j: perception::visible with the run's extensions (VisibilityConfig::extended: heights,
// fragments), against the boxes i knows (its tracks, itself) from j's position on its heard
// trajectory at j's sensor height. Ground truth agreement: sim/test/visibility_agreement_test.cc.
bool visible_to(const std::vector<perception::KnownBox>& known, std::size_t k, const Eigen::Vector2d& viewer,
                double sensor_z_m, double range_m) {
  return perception::visible(known, k, perception::ViewerSensor{viewer, sensor_z_m, range_m},
                             perception::VisibilityConfig::extended());
}

// What counts as moving: a track seen in at least kMinHits frames whose velocity is known to better
// than half its magnitude and whose centre has actually covered at least half the distance that
// velocity implies since it was first seen. A parked truck that LiDAR splits into fragments yields
// tracks whose centre jumps between fragments: a few to 20 m/s of phantom velocity that flips sign,
// which would stop planners for nothing and make the truck "relevant". Applied to every sensor's
// tracks, so senders share (and judge relevance with) filtered velocities.
constexpr int kMinHits = 4;
void keep_steady_velocities(std::vector<perception::Track>& tracks, std::map<int, std::pair<Time, Eigen::Vector2d>>& first_seen,
                            Time now) {
  std::map<int, std::pair<Time, Eigen::Vector2d>> live;
  for (auto& t : tracks) {
    auto it = first_seen.find(t.id.value);
    const auto first = it != first_seen.end() ? it->second : std::make_pair(now, Eigen::Vector2d(t.box.center));
    live.emplace(t.id.value, first);
    const double speed = t.velocity_mps.norm();
    const double sigma = std::sqrt(std::max(0.0, t.covariance(2, 2) + t.covariance(3, 3)));
    const double covered = (t.box.center - first.second).norm();
    const double implied = speed * (now - first.first).seconds();
    if (t.hits < kMinHits || sigma > 0.5 * speed || covered < 0.5 * implied) t.velocity_mps.setZero();
  }
  first_seen = std::move(live);
}

}  // namespace

struct Cooperation::Impl {
  Mode mode = Mode::kSingle;
  std::string algorithm = "greedy";
  std::uint64_t seed = 1;
  const ScenarioPlan* plan = nullptr;
  std::unique_ptr<perception::Scene> scene;
  std::unique_ptr<perception::DrivableMap> map;
  std::unique_ptr<perception::ObjectExtractor> extractor;
  perception::Tracker tracker;
  // Sensor slots: the scenario actors first (fixed), then background vehicles while they are in the
  // world; a slot a vehicle left is taken by the next one to enter (lowest first).
  std::vector<Sensor> sensors;
  std::size_t actor_sensors = 0;
  std::map<int, std::size_t> background_slot;  // vehicle id -> sensor slot
  std::vector<std::size_t> free_slots;         // ascending
  perception::LidarConfig lidar_config;
  std::vector<AgentSlot> agents;
  std::optional<std::size_t> ego_agent;
  std::size_t ego_sensor = 0, collider_sensor = 0;
  double lidar_range_m = 100.0;
  perception::RelevanceConfig relevance;
  // Radio.
  // Medium nodes: actor sensors 0..A-1, the RSU at A, background slot s at s + 1.
  std::unique_ptr<radio::Medium> medium;
  Mac mac = Mac::kTdma;
  std::unique_ptr<radio::SpsBulkMac> sps;  // mode-4 reservations persist from interval to interval
  std::uint64_t intervals = 0;
  std::optional<radio::PerModel> per;
  double rate_bps = 7.2e6;
  int frames = 4;
  double tx_power_dbm = 23.0;
  double domain_radius_m = 150.0;
  Eigen::Vector2d rsu{0, 0};
  bool rsu_is_ego = false;
  RngStream control_rng{1};
  std::map<int, std::vector<MapEntry>> rsu_maps;  // last object map the RSU got from each sensor
  // Logs.
  std::vector<results::ScheduleRow> schedule_rows;
  std::vector<results::DeliveryRow> delivery_rows;
  Time last_decision{-1};

  int rsu_node() const { return static_cast<int>(actor_sensors); }
  int node_of(std::size_t sensor) const { return static_cast<int>(sensor < actor_sensors ? sensor : sensor + 1); }
  // The sensor of a medium node; -1 for the RSU.
  int sensor_of(int node) const {
    return node < rsu_node() ? node : node == rsu_node() ? -1 : node - 1;
  }
  double delivery_probability(int tx_node, int rx_node) const;
  Status track_background(const WorldSnapshot& world);
  void release(std::size_t slot);
  Status sense(const WorldSnapshot& world);
  Trajectory trajectory_of(std::size_t sensor, Time now) const;
  void control_plane(Time now, std::vector<std::vector<MapEntry>>& maps);
  Status data_plane(Time now, const std::vector<std::vector<MapEntry>>& maps, CooperationStats& stats);
  void oracle(Time now);
  void plan_agents(Time now, CooperationStats& stats);
};

Cooperation::Cooperation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Cooperation::~Cooperation() = default;

Expected<std::unique_ptr<Cooperation>> Cooperation::create(const scenarios::Scenario& sc, const RoadNetwork& net,
                                                           const ScenarioPlan& plan) {
  auto impl = std::make_unique<Impl>();
  Impl& m = *impl;
  const auto& p = sc.params;
  const std::string mode = p.get_string("mode");
  m.mode = mode == "autocast" ? Mode::kAutocast : mode == "oracle" ? Mode::kOracle : Mode::kSingle;
  m.algorithm = p.get_string("scheduler");
  m.seed = static_cast<std::uint64_t>(p.get_int("seed"));
  m.plan = &plan;
  m.control_rng = RngStream(m.seed, "control_plane");

  auto scene = perception::Scene::build(net);
  if (!scene) return scene.error();
  m.scene = std::move(*scene);
  auto dmap = perception::DrivableMap::build(net, 0.25, 0.5);
  if (!dmap) return dmap.error();
  m.map = std::make_unique<perception::DrivableMap>(std::move(*dmap));
  perception::ExtractionConfig ex;
  ex.cell_m = p.get_double("perception.cell_m");
  m.extractor = std::make_unique<perception::ObjectExtractor>(m.map.get(), ex);

  perception::LidarConfig lc;
  lc.model = p.get_string("lidar.model");
  lc.azimuth_resolution_deg = p.get_double("lidar.azimuth_deg");
  lc.max_range_m = p.get_double("lidar.range_m");
  lc.mount_above_roof_m = p.get_double("lidar.mount_m");
  m.relevance.horizon_s = p.get_double("relevance_horizon_s");
  // As wide as the planners' conflict test (pass window up to 2 s plus the 1 s time margin set below):
  // an object the receiver's planner would yield to must count as relevant to it.
  m.relevance.time_slack_s = 3.0;
  m.lidar_range_m = lc.max_range_m;
  m.lidar_config = lc;
  for (std::size_t k = 0; k < plan.actors.size(); ++k) {
    const ActorPlan& a = plan.actors[k];
    auto lidar = perception::Lidar::create(lc, m.seed, VehicleId{static_cast<int>(k)});
    if (!lidar) return lidar.error();
    Sensor s{k, VehicleId{static_cast<int>(k)}, a.id, std::move(*lidar), {}, {}, {}, Eigen::Isometry3d::Identity(), {}, false,
             false, std::vector<std::optional<Trajectory>>(plan.actors.size()), {}, {}};
    if (a.id == "ego") m.ego_sensor = m.sensors.size();
    if (a.id == "collider") m.collider_sensor = m.sensors.size();
    m.sensors.push_back(std::move(s));
  }
  m.actor_sensors = m.sensors.size();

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
    planner::AgentParams ap;
    ap.avoid = spec->avoid;
    ap.planner.speed.target_speed_mps = a.speed_mps;
    // Parked vehicles seen as several fragments get jittery centres, i.e. a few m/s of phantom velocity:
    // below 2.5 m/s an object is a static obstacle for the grid, not a mover for conflict prediction.
    ap.planner.conflict.moving_speed_mps = 2.5;
    ap.planner.obstacles.moving_speed_mps = 2.5;
    // Hard clearance around obstacles: half the body width plus 0.3 m for the controller's tracking
    // error (up to 0.3 m on curves), so a vehicle pulling out past a parked truck does not scrape it.
    ap.planner.obstacles.clearance_m = 0.3;
    ap.planner.search.body_offset_m = std::max(0.0, vt->length_m / 2 - vt->width_m / 2);
    // Yield unless clearly first: a crossing vehicle that does not avoid (the left-turn collider)
    // would otherwise meet an ego that slowed in the turn after deciding to go.
    ap.planner.conflict.time_margin_s = 1.0;
    // Predict others as far ahead as relevance looks (the chapter's 8 s horizon), so a fast collider
    // is a conflict before the ego reaches the junction, not once it is in it.
    ap.planner.conflict.horizon_s = p.get_double("relevance_horizon_s");
    ap.planner.conflict_hold_s = 1.0;
    // Past the scenario lanes' end the route is done: the planner stops there.
    auto agent = planner::Agent::create(net, spec->lanes, init, ap);
    if (!agent) return Error{sc.file.string() + ": actor " + a.id + ": planner: " + agent.error().message};
    if (a.id == "ego") {
      agent->set_collider(VehicleId{static_cast<int>(m.collider_sensor)});
      // The last moment to brake (chapter 4, reaction time): the unreacting ego reaches the conflict
      // point at ego_conflict_time_s at constant speed v, and a stop at the braking limit b takes
      // v^2 / 2b metres, i.e. it must begin v / 2b seconds earlier.
      const double brake_lead_s = a.speed_mps / (2 * ap.controller.max_brake_mps2);
      agent->set_last_brake_time(Time::from_seconds(plan.ego_conflict_time_s - brake_lead_s));
      m.ego_agent = m.agents.size();
    }
    m.agents.push_back(AgentSlot{k, k, std::move(*agent)});
  }

  // Radio: one node per sensing vehicle, plus the RSU.
  radio::MediumConfig mc;
  auto model = radio::parse_pathloss_model(p.get_string("radio.pathloss"));
  if (!model) return model.error();
  mc.model = *model;
  const std::string ls = p.get_string("radio.link_state");
  mc.state_source = ls == "geometry" ? radio::LinkStateSource::kGeometry
                    : ls == "probability" ? radio::LinkStateSource::kProbability
                                          : radio::LinkStateSource::kAlwaysLos;
  mc.environment = mc.model == radio::PathLossModel::kTr37885Highway ? radio::LosEnvironment::kHighway : radio::LosEnvironment::kUrban;
  mc.shadowing = p.get_bool("radio.shadowing");
  mc.rayleigh_fading = p.get_bool("radio.fading");
  mc.seed = m.seed;
  m.medium = std::make_unique<radio::Medium>(static_cast<int>(m.sensors.size()) + 1, mc);
  auto per = radio::PerModel::logistic(radio::RadioTech::kLteV2x, static_cast<int>(p.get_int("radio.mcs")));
  if (!per) return Error{"--set radio.mcs = " + std::to_string(p.get_int("radio.mcs")) + ": " + per.error().message};
  m.per = *per;
  m.rate_bps = p.get_double("radio.rate_mbps") * 1e6;
  m.frames = static_cast<int>(p.get_int("radio.frames"));
  m.tx_power_dbm = p.get_double("radio.tx_power_dbm");
  m.domain_radius_m = p.get_double("radio.domain_radius_m");
  const std::string mac = p.get_string("radio.mac");
  m.mac = mac == "csma" ? Mac::kCsma : mac == "sps" ? Mac::kSps : Mac::kTdma;
  if (m.mac == Mac::kSps) {
    radio::SpsBulkParams sp;
    sp.rate_bps = m.rate_bps;
    sp.tx_power_dbm = m.tx_power_dbm;
    m.sps = std::make_unique<radio::SpsBulkMac>(m.medium->n_nodes(), sp, m.seed);
  }

  // The RSU: at the junction nearest the conflict point, or the ego as cluster head.
  const std::string rsu = p.get_string("rsu");
  const Junction* nearest = nullptr;
  double best = 1e300;
  for (const auto& j : net.junctions) {
    if (j.id.empty() || j.id[0] == ':' || j.outline.size() < 3) continue;
    const double d = (j.center - plan.conflict_point).norm();
    if (d < best) { best = d; nearest = &j; }
  }
  const bool junction_ok = nearest && best < 60.0;
  if (rsu == "junction" && !junction_ok) return Error{"--set rsu = junction: no junction within 60 m of the conflict point"};
  m.rsu_is_ego = rsu == "cluster_head" || (rsu == "auto" && !junction_ok);
  if (!m.rsu_is_ego) m.rsu = nearest->center;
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

// The link's chance without interference: what the RSU plans with and what decides control messages
// (the chapter's schedule is interference-free; under CSMA/SPS the data plane's real SINR differs).
double Cooperation::Impl::delivery_probability(int tx, int rx) const {
  const double signal = medium->rx_power_dbm(tx, rx, tx_power_dbm);
  const double sinr = radio::sinr_db(signal, 0.0, medium->noise_dbm(10e6));
  return 1.0 - per->per(sinr);
}

// A background vehicle left: its slot is free, and nobody keeps what it sent or heard.
void Cooperation::Impl::release(std::size_t slot) {
  Sensor& gone = sensors[slot];
  background_slot.erase(gone.id.value);
  gone.present = false;
  gone.tracks.clear();
  gone.tracker = {};
  gone.cloud = {};
  gone.inbox.clear();
  for (auto& h : gone.heard) h.reset();
  for (auto& s : sensors) {
    s.heard[slot].reset();
    std::erase_if(s.inbox, [&](const auto& kv) { return kv.first.first == static_cast<int>(slot); });
  }
  rsu_maps.erase(static_cast<int>(slot));
  for (auto& [owner, entries] : rsu_maps)
    for (auto& e : entries) std::erase_if(e.rewards, [&](const auto& r) { return r.first == static_cast<int>(slot); });
  free_slots.insert(std::lower_bound(free_slots.begin(), free_slots.end(), slot), slot);
}

// Background vehicles that entered get a sensor and a radio node, those that left lose them; in
// vehicle-id order, so the same run gives the same slots. A vehicle's LiDAR noise draws from
// (seed, "lidar", its vehicle id), whichever slot it takes.
Status Cooperation::Impl::track_background(const WorldSnapshot& world) {
  std::vector<std::size_t> gone;
  for (const auto& [id, slot] : background_slot)
    if (!world.find(VehicleId{id})) gone.push_back(slot);
  for (std::size_t slot : gone) release(slot);
  for (const VehicleState& v : world.vehicles) {
    if (v.role != Role::kBackground || background_slot.contains(v.id.value)) continue;
    if (static_cast<std::size_t>(v.id.value) < actor_sensors) continue;  // an actor
    auto lidar = perception::Lidar::create(lidar_config, seed, v.id);
    if (!lidar) return lidar.error();
    Sensor s{0, v.id, v.name, std::move(*lidar), {}, {}, {}, Eigen::Isometry3d::Identity(), v, false, true, {}, {}, {}};
    std::size_t slot;
    if (!free_slots.empty()) {
      slot = free_slots.front();
      free_slots.erase(free_slots.begin());
      s.heard.resize(sensors.size());
      sensors[slot] = std::move(s);
      medium->reset_node(node_of(slot));
      if (sps) sps->reset_node(node_of(slot));
    } else {
      slot = sensors.size();
      sensors.push_back(std::move(s));
      for (auto& other : sensors) other.heard.resize(sensors.size());
      medium->resize(node_of(slot) + 1);
      if (sps) sps->resize(node_of(slot) + 1);
    }
    background_slot[v.id.value] = slot;
  }
  return ok_status();
}

Status Cooperation::Impl::sense(const WorldSnapshot& world) {
  if (auto st = scene->update(world); !st) return st;
  if (auto st = track_background(world); !st) return st;
  std::vector<Eigen::Vector3d> antennas(static_cast<std::size_t>(medium->n_nodes()), Eigen::Vector3d(1e6, 1e6, 0));
  for (std::size_t k = 0; k < sensors.size(); ++k) {
    Sensor& s = sensors[k];
    const VehicleState* v = world.find(s.id);
    s.present = v != nullptr && (!s.background || background_slot.contains(s.id.value));
    if (!s.present) continue;  // gone (or a free slot): far away, never heard
    s.state = *v;
    s.lidar.scan(*scene, *v, world.time, s.cloud);
    s.pose = s.cloud.sensor_pose;
    const auto objects = extractor->extract(s.cloud);
    s.tracks = tracker.update(s.tracker, objects, world.time);
    keep_steady_velocities(s.tracks, s.first_seen, world.time);
    antennas[static_cast<std::size_t>(node_of(k))] = s.pose.translation();
  }
  antennas[static_cast<std::size_t>(rsu_node())] =
      rsu_is_ego ? antennas[ego_sensor] : Eigen::Vector3d(rsu.x(), rsu.y(), 5.0);
  medium->update_links(antennas, scene.get());
  return ok_status();
}

Trajectory Cooperation::Impl::trajectory_of(std::size_t k, Time now) const {
  // A planning vehicle broadcasts where it intends to go: its path at the nominal speed profile, not
  // the stop it plans for a conflict. Otherwise an object that makes it stop stops being relevant to
  // it (the stopped trajectory no longer reaches it), is no longer shared, is forgotten, and the
  // vehicle sets off again toward it.
  for (const auto& a : agents)
    if (a.sensor == k && !a.agent.last_plan().nominal.empty()) return a.agent.last_plan().nominal;
  Trajectory t;
  const VehicleState& v = sensors[k].state;
  const Pose2 p = v.pose;
  if (!sensors[k].background || v.speed_mps <= 0.0) {
    // A parked vehicle's trajectory: where it is, held for the relevance horizon.
    t.waypoints = {{p, now, 0.0}, {p, now + Time::from_seconds(5.0), 0.0}};
    return t;
  }
  // A background vehicle broadcasts constant velocity along its heading (SUMO drives it; we do not
  // know its plan), over the relevance horizon.
  const Eigen::Vector2d ahead = p.position() + v.speed_mps * relevance.horizon_s * p.forward();
  t.waypoints = {{p, now, v.speed_mps}, {{ahead.x(), ahead.y(), p.heading_rad}, now + Time::from_seconds(relevance.horizon_s), v.speed_mps}};
  return t;
}

void Cooperation::Impl::control_plane(Time now, std::vector<std::vector<MapEntry>>& maps) {
  const int n = static_cast<int>(sensors.size());
  // Trajectories first: each vehicle hears the others' broadcasts, or keeps the last one it heard.
  std::vector<Trajectory> broadcast(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j)
    if (sensors[j].present) broadcast[j] = trajectory_of(j, now);
  for (int i = 0; i < n; ++i) {
    if (!sensors[i].present) continue;
    for (int j = 0; j < n; ++j) {
      if (i == j || !sensors[j].present) continue;
      if (control_rng.bernoulli(delivery_probability(node_of(j), node_of(i)))) sensors[i].heard[j] = broadcast[j];
    }
  }
  // Object maps: v(i,k),j by shadow casting against what i knows, r(i,k),j from j's trajectory.
  maps.assign(n, {});
  for (int i = 0; i < n; ++i) {
    const Sensor& si = sensors[i];
    if (!si.present) continue;
    const std::vector<perception::KnownBox> known = perception::known_boxes(si.tracks, si.state, si.pose.translation().head<2>());
    for (std::size_t k = 0; k < si.tracks.size(); ++k) {
      const perception::Track& tr = si.tracks[k];
      MapEntry e{i, tr.id.value, tr.payload_bytes, {}};
      for (int j = 0; j < n; ++j) {
        if (j == i || !si.heard[j]) continue;
        if (tr.truth_vehicle == sensors[j].id) continue;  // j itself: it needs no picture of itself
        const Trajectory& tj = *si.heard[j];
        const bool v = visible_to(known, k, tj.at(now).position(), sensors[j].pose.translation().z(), lidar_range_m);
        const auto r = perception::relevance(tj, sensors[j].state.length_m, sensors[j].state.width_m, tr, now, relevance);
        const double y = (v ? 0.0 : 1.0) * (r.can_collide ? 1.0 : 0.0);
        if (y > 0) e.rewards.emplace_back(j, y);
      }
      maps[i].push_back(std::move(e));
    }
  }
}

Status Cooperation::Impl::data_plane(Time now, const std::vector<std::vector<MapEntry>>& maps, CooperationStats& stats) {
  const int n = static_cast<int>(sensors.size());
  const Eigen::Vector2d rsu_pos = rsu_is_ego ? sensors[ego_sensor].state.pose.position() : rsu;
  // The RSU hears object maps over the lossy channel; for a lost one it reuses the last it heard.
  for (int i = 0; i < n; ++i) {
    if (!sensors[i].present) {
      rsu_maps.erase(i);
      continue;
    }
    const bool own = rsu_is_ego && i == static_cast<int>(ego_sensor);
    if (own || control_rng.bernoulli(delivery_probability(node_of(i), rsu_node()))) rsu_maps[i] = maps[i];
  }
  // Scheduling domain: within R/2 of the RSU plus the guard band (speed limit x T_d, 40 mph -> 1.8 m).
  const double guard_m = 17.9 * kInterval.seconds();
  std::vector<int> domain;  // sensor indices
  for (int i = 0; i < n; ++i)
    if (sensors[i].present && (sensors[i].state.pose.position() - rsu_pos).norm() <= domain_radius_m + guard_m) domain.push_back(i);
  std::vector<int> slot(n, -1);
  for (std::size_t d = 0; d < domain.size(); ++d) slot[domain[d]] = static_cast<int>(d);

  scheduler::SchedulingProblem problem;
  for (int i : domain) problem.vehicles.push_back(sensors[i].id);
  std::vector<const MapEntry*> entries;
  for (int i : domain) {
    auto it = rsu_maps.find(i);
    if (it == rsu_maps.end()) continue;
    for (const MapEntry& e : it->second) {
      scheduler::SchedObject o;
      o.owner = slot[i];
      o.id = ObjectId{e.track};
      o.size_bytes = std::max<std::int64_t>(e.bytes, 1);
      for (const auto& [j, y] : e.rewards)
        if (slot[j] >= 0) o.interests.push_back({slot[j], y});
      std::sort(o.interests.begin(), o.interests.end(), [](const auto& a, const auto& b) { return a.receiver < b.receiver; });
      if (o.interests.empty()) continue;
      problem.objects.push_back(std::move(o));
      entries.push_back(&e);
    }
  }
  const int c = static_cast<int>(domain.size());
  problem.p.assign(static_cast<std::size_t>(c) * c, 0.0);
  for (int a = 0; a < c; ++a)
    for (int b = 0; b < c; ++b) problem.p[a * c + b] = a == b ? 1.0 : delivery_probability(node_of(domain[a]), node_of(domain[b]));
  auto made = scheduler::make_frames(rate_bps, kInterval, frames);
  if (!made) return made.error();
  problem.frames = *made;
  if (problem.objects.empty()) return ok_status();
  for (const auto& o : problem.objects)
    for (const auto& in : o.interests) stats.requested_reward += in.reward;
  auto alg = scheduler::parse_algorithm(algorithm);
  if (!alg) return alg.error();
  scheduler::SchedulerOptions opt;
  opt.seed = seed ^ static_cast<std::uint64_t>(now.ns);
  auto schedule = scheduler::run_scheduler(*alg, problem, opt);
  if (!schedule) return schedule.error();

  // The schedule goes out over the lossy channel: a vehicle that misses it does not transmit.
  std::vector<bool> has_schedule(n, false);
  for (int i : domain) {
    const bool own = rsu_is_ego && i == static_cast<int>(ego_sensor);
    has_schedule[i] = own || control_rng.bernoulli(delivery_probability(rsu_node(), node_of(i)));
  }
  // The scheduled objects as packets: frame by frame, in schedule order. Under central TDMA they go
  // back to back in their frame; under CSMA/CA a sender queues its frame's objects at the frame start
  // and contends; under SPS each sender sends its objects, in order, on the subframes it reserved.
  struct Packet { int frame; int object; int sender_node; Time frame_start; Time frame_end; Time offset; Time duration; };
  std::vector<Packet> packets;  // packet id = index
  Time frame_start{};
  for (std::size_t f = 0; f < schedule->frames.size(); ++f) {
    Time offset = frame_start;
    for (const auto& tx : schedule->frames[f]) {
      const auto& obj = problem.objects[tx.object];
      const Time dur = radio::tdma_slot_duration(static_cast<int>(obj.size_bytes), rate_bps);
      results::ScheduleRow row;
      row.t_s = now.seconds();
      row.frame = static_cast<int>(f);
      row.sender = sensors[domain[obj.owner]].name;
      row.object = obj.id.value;
      for (const auto& in : obj.interests) {
        row.receivers.push_back(sensors[domain[in.receiver]].name);
        row.reward += in.reward;
      }
      schedule_rows.push_back(row);
      stats.scheduled_reward += row.reward;
      stats.intended += static_cast<long long>(obj.interests.size());
      if (has_schedule[domain[obj.owner]])
        packets.push_back({static_cast<int>(f), tx.object, node_of(domain[obj.owner]), frame_start,
                           frame_start + problem.frames[f].duration, offset, dur});
      offset = offset + dur;
    }
    frame_start = frame_start + problem.frames[f].duration;
  }
  EventQueue q;
  std::vector<radio::RxOutcome> outcomes;
  const auto sink = [&](const radio::RxOutcome& o) { outcomes.push_back(o); };
  const auto bytes_of = [&](const Packet& pk) { return static_cast<int>(problem.objects[pk.object].size_bytes); };
  ++intervals;
  // Each MAC's clock starts at 0 for each interval: it only orders the transmissions of this one.
  switch (mac) {
    case Mac::kTdma: {
      radio::TdmaSchedule tdma;
      tdma.interval = kInterval;
      for (std::size_t k = 0; k < packets.size(); ++k)
        // A slot must end in its frame (microsecond rounding can overrun a full frame): else it is lost.
        if (packets[k].offset + packets[k].duration <= std::min(packets[k].frame_end, kInterval))
          tdma.slots.push_back({packets[k].sender_node, packets[k].offset, packets[k].duration, bytes_of(packets[k]),
                                static_cast<std::int64_t>(k)});
      radio::TdmaParams tp;
      tp.tx_power_dbm = tx_power_dbm;
      tp.rate_bps = rate_bps;
      radio::TdmaMac tdma_mac(*medium, q, tp, *per, sink);
      if (auto st = tdma_mac.execute(tdma, Time{}); !st) return st;
      while (q.run_next()) {}
      break;
    }
    case Mac::kCsma: {
      radio::CsmaParams cp;
      cp.tx_power_dbm = tx_power_dbm;
      cp.rate_bps = rate_bps;
      cp.queue_limit = static_cast<int>(packets.size()) + 1;  // the schedule is the queue: nothing replaced
      cp.epoch = intervals;
      radio::CsmaMac csma(*medium, q, cp, *per, sink);
      for (std::size_t k = 0; k < packets.size(); ++k)
        csma.enqueue(packets[k].sender_node, packets[k].frame_start, bytes_of(packets[k]), static_cast<std::int64_t>(k));
      while (q.run_next()) {}  // backlog past the interval runs out, but only what ends within it counts
      break;
    }
    case Mac::kSps: {
      std::vector<radio::SpsBulkPacket> sp;
      for (std::size_t k = 0; k < packets.size(); ++k)
        sp.push_back({packets[k].sender_node, bytes_of(packets[k]), static_cast<std::int64_t>(k)});
      sps->run_interval(*medium, sp, *per, sink);
      break;
    }
  }
  for (const auto& o : outcomes) {
    const int receiver = sensor_of(o.receiver);
    if (receiver < 0 || o.packet_id < 0) continue;
    const auto& obj = problem.objects[packets[static_cast<std::size_t>(o.packet_id)].object];
    double y = 0;
    for (const auto& in : obj.interests)
      if (domain[in.receiver] == receiver) y = in.reward;
    if (y <= 0) continue;  // log the receivers the object was scheduled for
    const int sender = domain[obj.owner];
    results::DeliveryRow d;
    d.t_s = now.seconds();
    d.sender = sensors[sender].name;
    d.receiver = sensors[receiver].name;
    d.object = obj.id.value;
    d.bytes = obj.size_bytes;
    d.delivered = o.delivered && o.end <= kInterval;  // later is too late: the next interval's schedule rules
    if (d.delivered) {
      d.latency_ms = o.end.seconds() * 1e3;
      stats.delivered += 1;
      stats.delivered_reward += y;
      stats.latency_ms_sum += *d.latency_ms;
      // The receiver gets the sender's current cloud of that track, in the sender's frame.
      for (const auto& tr : sensors[sender].tracks)
        if (tr.id.value == obj.id.value)
          sensors[receiver].inbox[{sender, tr.id.value}] =
              perception::make_shared(tr, sensors[sender].id, sensors[sender].pose, now);
    }
    delivery_rows.push_back(std::move(d));
  }
  return ok_status();
}

void Cooperation::Impl::oracle(Time now) {
  // Every object relevant to the ego, from every other vehicle, delivered at once.
  Sensor& ego = sensors[ego_sensor];
  const Trajectory te = trajectory_of(ego_sensor, now);
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    if (i == ego_sensor || !sensors[i].present) continue;
    for (const auto& tr : sensors[i].tracks) {
      if (tr.truth_vehicle == ego.id) continue;
      if (!perception::relevance(te, ego.state.length_m, ego.state.width_m, tr, now, relevance).can_collide) continue;
      ego.inbox[{static_cast<int>(i), tr.id.value}] = perception::make_shared(tr, sensors[i].id, sensors[i].pose, now);
    }
  }
}

void Cooperation::Impl::plan_agents(Time now, CooperationStats& stats) {
  for (auto& a : agents) {
    Sensor& s = sensors[a.sensor];
    std::vector<perception::Track> tracks = s.tracks;
    if (ego_agent && &a == &agents[*ego_agent] && mode != Mode::kSingle) {
      std::erase_if(s.inbox, [&](const auto& kv) { return now - kv.second.capture_time > kInboxLifetime; });
      std::vector<perception::SharedObject> received;
      for (const auto& [key, obj] : s.inbox) received.push_back(obj);
      auto fused = perception::fuse(s.tracks, received, s.pose, now);
      tracks = std::move(fused.tracks);
      // Ground truth for the awareness bookkeeping only: which vehicle a received object is. fuse()
      // numbers a received track 1'000'000 * (sender + 1) + the sender's track id.
      for (auto& t : tracks) {
        if (!t.shared) continue;
        for (const auto& [key, obj] : s.inbox)
          if (t.id.value == 1'000'000 * (obj.sender.value + 1) + obj.source_id.value)
            for (const auto& src : sensors[static_cast<std::size_t>(key.first)].tracks)
              if (src.id == obj.source_id) t.truth_vehicle = src.truth_vehicle;
      }
      for (const auto& t : tracks)
        if (t.shared) {
          ++stats.fused;
          stats.staleness_ms_sum += t.age.seconds() * 1e3;
        }
    }
    a.agent.plan(now, tracks, {});
  }
}

Status Cooperation::after_step(const WorldSnapshot& world) {
  Impl& m = *impl_;
  if (world.time.ns % kInterval.ns != 0 && m.last_decision.ns >= 0) return ok_status();
  m.last_decision = world.time;
  if (auto st = m.sense(world); !st) return st;
  if (m.mode == Mode::kAutocast) {
    std::vector<std::vector<MapEntry>> maps;
    m.control_plane(world.time, maps);
    if (auto st = m.data_plane(world.time, maps, stats_); !st) return st;
  } else if (m.mode == Mode::kOracle) {
    m.oracle(world.time);
  }
  m.plan_agents(world.time, stats_);
  return ok_status();
}

void Cooperation::fill(results::RunResult& r, std::vector<results::ScheduleRow>& schedules,
                       std::vector<results::DeliveryRow>& deliveries) const {
  const Impl& m = *impl_;
  if (m.ego_agent) {
    const planner::AgentRecord& rec = m.agents[*m.ego_agent].agent.record();
    r.reaction_time_s = rec.reaction_time_s();
    if (rec.first_aware_own) r.aware_own_s = rec.first_aware_own->seconds();
    if (rec.first_aware_shared) r.aware_shared_s = rec.first_aware_shared->seconds();
    if (r.aware_own_s || r.aware_shared_s) {
      const double own = r.aware_own_s.value_or(1e300), shared = r.aware_shared_s.value_or(1e300);
      r.awareness_source = own <= shared ? results::AwarenessSource::kOwn : results::AwarenessSource::kShared;
    }
  }
  if (m.mode == Mode::kAutocast) {
    // Chapter 4: "the percentage of the object reward [that] is received", of everything the RSU
    // knew was useful (so bandwidth limits show, Fig. 4.14); of the scheduled reward as a second figure.
    if (stats_.requested_reward > 0) r.reward_ratio = stats_.delivered_reward / stats_.requested_reward;
    if (stats_.scheduled_reward > 0) r.delivered_scheduled_ratio = stats_.delivered_reward / stats_.scheduled_reward;
    if (stats_.intended > 0) r.object_loss_rate = 1.0 - static_cast<double>(stats_.delivered) / static_cast<double>(stats_.intended);
    if (stats_.delivered > 0) r.scheduled_latency_ms = stats_.latency_ms_sum / static_cast<double>(stats_.delivered);
  }
  if (stats_.fused > 0) r.staleness_ms = stats_.staleness_ms_sum / static_cast<double>(stats_.fused);
  schedules = m.schedule_rows;
  deliveries = m.delivery_rows;
}

CooperationFrame Cooperation::frame() const {
  const Impl& m = *impl_;
  CooperationFrame f;
  f.time = m.last_decision;
  for (std::size_t k = 0; k < m.agents.size(); ++k) {
    const AgentSlot& a = m.agents[k];
    const Sensor& s = m.sensors[a.sensor];
    if (!s.present) continue;
    PlanningAgentView v;
    v.actor = s.name;
    v.role = m.plan->actors[a.actor].role;
    v.sensor = s.pose.translation().head<2>();
    v.visible_area = perception::visible_area(s.cloud, m.lidar_range_m);
    for (const auto& w : a.agent.trajectory().waypoints) v.planned_path.push_back(w.pose.position());
    for (const auto& t : s.tracks) v.own_tracks.push_back(t.box);
    // Only the ego fuses (plan_agents), and only outside mode single.
    v.fuses_shared = m.ego_agent && k == *m.ego_agent && m.mode != Mode::kSingle;
    if (v.fuses_shared)
      for (const auto& [key, obj] : s.inbox) {
        const auto world = perception::transform_points(obj.points_sender, obj.sender_pose, Eigen::Isometry3d::Identity());
        if (world.empty()) continue;
        v.received.push_back({perception::fit_box(world), m.sensors[static_cast<std::size_t>(key.first)].name,
                              (f.time - obj.capture_time).seconds()});
      }
    f.agents.push_back(std::move(v));
  }
  return f;
}

}  // namespace autocast::sim
