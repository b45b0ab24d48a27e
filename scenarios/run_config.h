// The typed configuration of one run: every parameter of scenarios/params.h, resolved and validated,
// as sub-structs per concern. The rest of the code reads these fields, never a string key; the
// parameter's key, unit, range and one-line doc are in the schema (param_schema), which `autocast
// scenarios` lists and every stored run's params_json holds in full.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "radio_models/mac_kind.h"
#include "radio_models/medium.h"
#include "radio_models/pathloss.h"
#include "scheduler/algorithms.h"
#include "sim/core/status.h"
#include "sim/core/time.h"

namespace autocast::scenarios {

class Params;

// mode = none: no cooperation stack at all (nothing senses or plans; the scripted actors never react).
// Every other mode is a cooperation mode registered by sim (sim/modes.h; see register_mode_choice).
inline constexpr const char* kNoCooperation = "none";

// Where the AutoCast scheduler runs.
enum class RsuPlacement { kAuto, kJunction, kClusterHead, kNone, kList };

// One item of `--set rsu=A;B;...` as written (resolved against the network by resolve_rsu_sites).
struct RsuItem {
  enum class Kind { kJunction, kMap, kGeo };
  Kind kind = Kind::kJunction;
  std::string junction;        // kJunction: the junction id
  double a = 0.0, b = 0.0;     // kMap: x, y (m); kGeo: latitude, longitude (deg)
  std::string text;            // the item as given, for messages
  bool operator==(const RsuItem&) const = default;
};

// An RSU of the list on the map (scenarios/rsu_sites.h).
struct RsuSite {
  std::string junction;        // the junction it stands at; "" for coordinates
  double x_m = 0.0, y_m = 0.0; // map frame
  bool operator==(const RsuSite&) const = default;
};

// When each vehicle's LiDAR completes its frames.
enum class LidarPhase {
  kAligned,  // every sensor at t = 0, T, 2T, ... (the chapter's synchronised set-up)
  kRandom,   // each sensor offset by a uniform draw in [0, T) from (seed, "lidar.phase", vehicle)
};

struct RunTiming {
  std::uint64_t seed = 1;
  Time timeout{Time::from_seconds(40.0)};
  Time traffic_step{Time::from_ms(20)};
  Time decision_interval{Time::from_ms(100)};  // AutoCast T_d: control plane, schedule, data plane, planning
  bool operator==(const RunTiming&) const = default;
};

// The scenario's timing (start positions follow from it, sim/actor_plan.cc).
struct ActorTiming {
  double collider_speed_kmh = 30.0;
  double ego_speed_kmh = 20.0;
  double delta_s = 0.0;
  double ego_lead_s = 8.0;
  double overtake_clearance_m = 2.0;   // gap kept to the parked vehicle at the ends of the pass
  double overtake_ramp_s = 1.2;        // duration of each lane change of the pass
  double overtake_min_ramp_m = 12.0;
  // sync = "ego" (planner/arrival_sync.h): gain in m/s^2 per s of timing error, the hold distance,
  // the floor of the ego's speed in its time-to-point (a share of its route speed), the cap on the
  // synchronised speed.
  double sync_gain = 2.0;
  double sync_hold_m = 25.0;
  double sync_ego_floor_ratio = 0.5;
  double sync_max_speed_ratio = 1.5;
  bool operator==(const ActorTiming&) const = default;
};

struct OutcomeConfig {
  double near_miss_m = 2.0;            // in the conflict area
  double ttc_s = 1.5;                  // min TTC at or below: near miss
  double pet_s = 1.5;                  // PET at or below: near miss
  double block_ahead_m = 10.0;         // deadlock: stopped this close ahead of the other
  double deadlock_s = 5.0;
  double settle_after_crash_s = 1.0;   // the run goes on this long after a crash, then stops
  double clear_past_conflict_m = 20.0; // both this far past the conflict point: nothing more can happen
  double route_end_margin_m = 1.0;     // a driven actor this close to its route's end has arrived
  bool operator==(const OutcomeConfig&) const = default;
};

struct BackgroundConfig {
  bool enabled = false;
  double veh_per_h = 600.0;
  double min_gap_m = 2.0;              // SUMO minGap of the background vType
  int count = 0;                       // > 0: this many kept in the network instead of Poisson arrivals
  bool operator==(const BackgroundConfig&) const = default;
};

// Which SUMO-driven vehicles sense and take part in AutoCast (sim/fleet.h EquipPolicy).
struct EquipConfig {
  double penetration = 1.0;                 // share equipped, drawn per vehicle
  std::vector<std::string> types;           // vType ids / SUMO vClasses; empty = any
  std::string ego;                          // --sumocfg: SUMO id of the vehicle the planner drives; empty = none
  double awareness_radius_m = 100.0;        // the awareness ratio counts vehicles this close
  bool operator==(const EquipConfig&) const = default;
};

// Which of a SUMO configuration's polygons are buildings and how tall (sim/sumo_traffic.h BuildingRules).
struct BuildingConfig {
  std::vector<std::string> types{"building"};  // polygon type prefixes; empty = none occludes
  double default_height_m = 10.0;
  double level_height_m = 3.0;                  // per building:levels
  bool operator==(const BuildingConfig&) const = default;
};

struct PerceptionConfig {
  std::string lidar_model = "HDL-64E";
  double azimuth_deg = 0.4;
  double range_m = 100.0;
  double mount_m = 0.5;
  double rotation_hz = 10.0;
  double range_noise_m = 0.02;
  double dropout = 0.0;
  LidarPhase phase = LidarPhase::kAligned;
  double cell_m = 0.4;                 // BEV occupancy cell
  double extent_m = 0.0;               // BEV grid half side; 0 = the LiDAR's range
  double drivable_cell_m = 0.25;       // drivable-map raster
  double drivable_margin_m = 0.5;      // lanes widened by this on both sides (kerbs)
  // A track's velocity counts after this many frames, when known to steady_sigma_ratio of its
  // magnitude and the track has covered steady_covered_ratio of the distance it implies.
  int steady_min_hits = 4;
  double steady_sigma_ratio = 0.5;
  double steady_covered_ratio = 0.5;
  bool operator==(const PerceptionConfig&) const = default;
};

struct CooperationConfig {
  double relevance_horizon_s = 8.0;
  double relevance_slack_s = 3.0;       // timing slack of r(i,k),j
  double parked_trajectory_s = 5.0;     // a parked vehicle broadcasts its pose held this long
  Time inbox_lifetime{Time::from_ms(1500)};  // a received object is dropped when older
  double duplicate_gate_m = 1.5;        // fusion: a received object this close to an own track is it
  std::string scheduler = "greedy";   // a registered scheduler's name (scheduler/registry.h)
  RsuPlacement rsu = RsuPlacement::kAuto;
  std::vector<RsuItem> rsu_list;        // rsu = a list (kList)
  double cluster_cell_m = 300.0;        // distributed AutoCast's grid cell side R (resolved: 0 = 2 x domain radius)
  double rsu_height_m = 5.0;            // RSU antenna height
  double rsu_max_offset_m = 60.0;       // a junction farther from the conflict point has no RSU
  bool operator==(const CooperationConfig&) const = default;
};

struct RadioConfig {
  double rate_bps = 7.2e6;
  int frames = 4;
  double tx_power_dbm = 23.0;
  double bandwidth_hz = 10e6;           // noise bandwidth of the control-plane link budget
  radio::PathLossModel pathloss = radio::PathLossModel::kTr37885Urban;
  radio::LinkStateSource link_state = radio::LinkStateSource::kGeometry;
  bool shadowing = true;
  bool fading = false;
  std::string mac = "tdma";           // a registered data-plane MAC's name (radio_models/data_plane_mac.h)
  int mcs = 7;
  std::string per_model = "auto";     // radio::per_model_names(): auto = the MAC's own receiver (radio::data_plane_per)
  double domain_radius_m = 150.0;
  double guard_speed_mps = 17.9;        // speed limit for the domain's guard band (40 mph)
  bool operator==(const RadioConfig&) const = default;
};

struct PlannerConfig {
  double moving_speed_mps = 2.5;        // slower objects are static obstacles
  double clearance_m = 0.3;             // hard clearance beyond half the body width
  double horizon_s = 8.0;               // conflict prediction horizon
  double time_margin_s = 1.0;           // yield unless first by this much
  double conflict_hold_s = 1.5;         // a vanished conflict is held this long (the PET near-miss threshold)
  double stop_margin_m = 2.0;           // stop this far before a conflict's onset
  double stop_decel_mps2 = 2.0;         // planned stops brake at this rate (comfort)
  double max_brake_mps2 = 6.0;          // braking limit (controller and reaction time)
  double road_overhang_m = 0.45;        // how far the body may overhang the road's edge
  double crawl_speed_mps = 1.5;         // creep on without the clearance at up to this speed when no way is left (0 = never)
  double lane_change_s = 4.0;           // a route's lane change takes this long at the target speed
  double lane_change_drift_mps = 3.0;   // waiting for a gap: this much slower than the car given way to
  bool use_trajectories = false;        // also yield to heard trajectories (cooperative awareness)
  bool operator==(const PlannerConfig&) const = default;
};

// Faults injected into the AutoCast planes (all off by default).
struct FaultConfig {
  double control_loss = 0.0;      // extra loss of each control message
  double schedule_loss = 0.0;     // extra loss of each schedule broadcast
  std::optional<Time> rsu_down_from, rsu_down_to;  // RSU outage window [from, to)
  double lidar_failure = 0.0;     // chance per vehicle (not the ego) that its LiDAR is dead all run
  double pose_sigma_m = 0.0;      // senders' position error in the pose they share with
  double yaw_sigma_deg = 0.0;
  bool rsu_down(Time t) const { return rsu_down_from && t >= *rsu_down_from && t < *rsu_down_to; }
  bool operator==(const FaultConfig&) const = default;
};

// Misbehaving senders (attack.*): who lies and how; all off by default.
enum class AttackKind { kNone, kPhantom, kWithhold, kShift };
struct AttackConfig {
  AttackKind kind = AttackKind::kNone;
  std::vector<std::string> senders;   // scenario actor ids that misbehave
  double share = 0.0;                 // chance per background vehicle that it misbehaves
  bool target_all = false;            // withhold / shift every track, not only the collider's
  double shift_m = 5.0;
  int phantoms = 1;
  double phantom_ahead_m = 30.0;      // along the ego's broadcast trajectory
  double phantom_spacing_m = 8.0;
  double phantom_length_m = 4.6, phantom_width_m = 1.9, phantom_height_m = 1.5;
  bool active() const { return kind != AttackKind::kNone && (!senders.empty() || share > 0); }
  bool operator==(const AttackConfig&) const = default;
};

// The receiver's plausibility check of shared objects (defense.*).
struct DefenseConfig {
  bool plausibility = false;
  double support_m = 3.0;   // an own track / another sender's object this close supports an object
  int witnesses = 1;        // contradicting witnesses needed to reject
  double around_m = 10.0;   // a witness reporting objects this close to the spot observes it
  int free_rays = 10;       // own rays through an object's volume that make it free space
  double ground_clear_m = 0.3;
  bool operator==(const DefenseConfig&) const = default;
};

// ETSI collective perception (mode cpm, sim/cpm.h; cpm.* keys).
struct CpmConfig {
  std::string mac = "csma";            // the CPMs' MAC (radio.mac is AutoCast's data plane)
  double check_ms = 100.0;             // T_GenCpm
  double position_m = 4.0;             // inclusion thresholds since the last inclusion
  double speed_mps = 0.5;
  double heading_deg = 4.0;
  double max_gap_ms = 1000.0;          // T_GenCpmMax
  double person_max_gap_ms = 500.0;
  double sensor_info_ms = 1000.0;      // sensor information container period
  int mtu_bytes = 1100;                // segmentation threshold
  int overhead_bytes = 0;              // lower layers' bytes per segment on air
  bool operator==(const CpmConfig&) const = default;
};

// How a run executes; changes no result (left out of the run id).
struct ExecutionConfig {
  int threads = 1;                     // per-vehicle stages' worker threads (resolved: 0 = the cores)
  bool operator==(const ExecutionConfig&) const = default;
};

struct RunConfig {
  std::string mode = kNoCooperation;  // kNoCooperation or a registered cooperation mode's name
  bool cooperates() const { return mode != kNoCooperation; }
  ExecutionConfig execution;
  RunTiming run;
  ActorTiming actors;
  OutcomeConfig outcome;
  BackgroundConfig background;
  EquipConfig equip;
  BuildingConfig buildings;
  PerceptionConfig perception;
  CooperationConfig cooperation;
  RadioConfig radio;
  PlannerConfig planner;
  FaultConfig fault;
  AttackConfig attack;
  DefenseConfig defense;
  CpmConfig cpm;
  bool operator==(const RunConfig&) const = default;
};

// The typed view of validated parameters. Cross-field checks (the traffic step divides the decision
// interval) fail with a message naming the keys.
Expected<RunConfig> resolve_config(const Params& params, const std::string& where = "--set");

}  // namespace autocast::scenarios
