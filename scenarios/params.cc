#include "scenarios/params.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "radio_models/data_plane_mac.h"
#include "scenarios/run_config.h"
#include "scheduler/registry.h"
#include "sim/core/check.h"

namespace autocast::scenarios {
namespace {

ParamSpec dbl(std::string key, double def, double lo, double hi, std::string help, bool lo_excl = false) {
  std::string unit = unit_of_key(key);
  return ParamSpec{std::move(key), ParamType::kDouble, def, lo, hi, lo_excl, {}, std::move(help), std::move(unit)};
}
ParamSpec integer(std::string key, std::int64_t def, double lo, double hi, std::string help, bool lo_excl = false) {
  std::string unit = unit_of_key(key);
  return ParamSpec{std::move(key), ParamType::kInt, def, lo, hi, lo_excl, {}, std::move(help), std::move(unit)};
}
ParamSpec boolean(std::string key, bool def, std::string help) {
  return ParamSpec{std::move(key), ParamType::kBool, def, 0, 1, false, {}, std::move(help), ""};
}
ParamSpec choice(std::string key, std::string def, std::vector<std::string> choices, std::string help) {
  return ParamSpec{std::move(key), ParamType::kString, std::move(def), 0, 0, false, std::move(choices), std::move(help), ""};
}

ParamSpec execution(ParamSpec s) {
  s.affects_results = false;
  return s;
}

const char* type_name(ParamType t) {
  switch (t) {
    case ParamType::kBool: return "a boolean (true/false)";
    case ParamType::kInt: return "an integer";
    case ParamType::kDouble: return "a number";
    case ParamType::kString: return "a string";
  }
  return "?";
}

std::string range_text(const ParamSpec& s) {
  std::ostringstream os;
  os << (s.min_exclusive ? "> " : ">= ") << s.min;
  if (s.max < 1e299) os << " and <= " << s.max;
  return os.str();
}

}  // namespace

std::string unit_of_key(const std::string& key) {
  static const std::pair<const char*, const char*> suffixes[] = {
      {"_veh_per_h", "veh/h"}, {"_mps2", "m/s^2"}, {"_mps", "m/s"}, {"_kmh", "km/h"}, {"_mbps", "Mbps"},
      {"_mhz", "MHz"}, {"_hz", "Hz"}, {"_dbm", "dBm"}, {"_deg", "deg"}, {"_ms", "ms"}, {"_m", "m"}, {"_s", "s"}};
  for (const auto& [suffix, unit] : suffixes)
    if (key.ends_with(suffix)) return unit;
  return "";
}

namespace {

struct ModeChoices {
  std::vector<std::string> names{kNoCooperation};
  std::string help = std::string(kNoCooperation) + " = scripted actors never react (calibration)";
  bool read = false;  // the schema was built: a later registration would not be seen
};
ModeChoices& mode_choices() {
  static ModeChoices m;  // function-local: initialised on first use, whatever the order of statics
  return m;
}

// "name = doc; ..." of a registry's entries, for a key's help.
template <class Entries>
std::string registry_help(const Entries& entries) {
  std::string out;
  for (const auto& e : entries) out += (out.empty() ? "" : "; ") + std::string(e.name) + " = " + std::string(e.doc);
  return out;
}

ParamSpec mode_spec() {
  ModeChoices& m = mode_choices();
  m.read = true;
  return choice("mode", kNoCooperation, m.names, m.help);
}

}  // namespace

void register_mode_choice(std::string name, std::string help) {
  ModeChoices& m = mode_choices();
  AC_CHECK_MSG(!m.read, "mode " + name + " registered after the parameter schema was read");
  m.help += "; " + name + " = " + help;
  m.names.push_back(std::move(name));
}

const std::vector<ParamSpec>& param_schema() {
  static const std::vector<ParamSpec> schema = {
      mode_spec(),  // none and sim's registered cooperation modes (register_mode_choice)
      // The accepted names are the registry's (scheduler/registry.h): a new scheduler needs no line here.
      choice("scheduler", "greedy", scheduler::scheduler_names(), "AutoCast scheduler at the RSU (mode=autocast): " + registry_help(scheduler::registered_schedulers())),
      integer("seed", 1, 0, 9.0e18, "run seed: SUMO --seed and every random stream"),
      dbl("timeout_s", 40.0, 0.0, 3600.0, "simulated time limit", true),
      integer("step_ms", 20, 0, 100, "traffic step; must divide the decision interval (interval_ms)", true),
      dbl("collider_speed_kmh", 30.0, 0.0, 200.0, "collider's base speed", true),
      dbl("ego_speed_kmh", 20.0, 0.0, 200.0, "ego's target speed", true),
      dbl("delta_s", 0.0, -30.0, 30.0, "collider reaches the conflict point delta s after the ego would (negative: before)"),
      dbl("ego_lead_s", 8.0, 0.0, 120.0, "time the unreacting ego needs to reach the conflict point from its start", true),
      dbl("near_miss_m", 2.0, 0.0, 100.0, "ego-collider distance below which a run without contact is a near miss, while both are in their conflict area (chapter 4's 2 m)", true),
      dbl("deadlock_s", 5.0, 0.0, 600.0, "ego and a collider blocking each other both stopped this long without progress, the ego never through = deadlock", true),
      boolean("background", false, "add the scenario's background stream"),
      dbl("background_veh_per_h", 600.0, 0.0, 20000.0, "background stream flow"),
      // Market penetration (--sumocfg runs, and the scenarios' background stream).
      dbl("penetration", 1.0, 0.0, 1.0, "share of SUMO-driven vehicles equipped with LiDAR + radio, drawn per vehicle from (seed, its SUMO id)"),
      choice("equipped_types", "", {}, "comma-separated vType ids or SUMO vClasses (passenger, truck, ...) that may be equipped; empty = every type"),
      choice("ego", "", {},
             "--sumocfg with mode single/autocast/oracle: the SUMO vehicle id that the AutoCast planner drives from its departure (always equipped; judged against every other vehicle); empty = SUMO drives everyone"),
      dbl("awareness.radius_m", 100.0, 0.0, 5000.0, "environmental awareness ratio: the vehicles within this distance of each equipped vehicle are the ones it should know", true),
      // Occluders from the scenario's SUMO polygons (its additional-files, e.g. polyconvert's .poly.xml).
      choice("buildings.types", "building", {},
             "comma-separated SUMO polygon type prefixes that are buildings (LiDAR and radio occluders; polyconvert writes building, building.yes, ...); empty = no polygon occludes"),
      dbl("buildings.default_height_m", 10.0, 0.0, 1000.0, "height of a building polygon with neither a height nor a building:levels param", true),
      dbl("buildings.level_height_m", 3.0, 0.0, 100.0, "height per OSM building:levels (used when a building polygon has no height param)", true),
      integer("background_count", 0, 0, 2000,
              "with background: keep this many background vehicles in the network (one enters, on the scenario's next background route, whenever fewer are in or waiting to enter); 0 = Poisson arrivals at background_veh_per_h"),
      // Perception (modes single, autocast, oracle).
      choice("lidar.model", "HDL-64E", {"HDL-64E", "HDL-32E", "VLP-32C", "VLP-16"}, "LiDAR on every sensing vehicle"),
      dbl("lidar.azimuth_deg", 0.4, 0.0, 10.0, "azimuth step between firings (0 = the model's datasheet figure)"),
      dbl("lidar.range_m", 100.0, 0.0, 500.0, "LiDAR max range", true),
      dbl("lidar.mount_m", 0.5, 0.0, 5.0, "sensor height above the roof (AutoCast's CARLA set-up: 0.5 m)"),
      dbl("perception.cell_m", 0.4, 0.05, 2.0, "BEV occupancy cell"),
      dbl("perception.extent_m", 0.0, 0.0, 500.0, "objects are extracted within this distance of the sensor (the BEV grid's half side); 0 = the LiDAR's range"),
      dbl("relevance_horizon_s", 15.0, 0.0, 60.0, "how far ahead r(i,k),j extrapolates trajectories (the chapter: trajectories that can collide at some point; its awareness reaches 13.3 s)", true),
      // V2X (mode autocast). Every one is a sweep axis for channel studies.
      dbl("radio.rate_mbps", 7.2, 0.0, 1000.0, "data-plane PHY rate B (AutoCast: LTE-Direct QPSK 10 MHz ~7.2 Mbps)", true),
      integer("radio.frames", 4, 1, 100, "PHY frames per 100 ms decision interval"),
      dbl("radio.tx_power_dbm", 23.0, -30.0, 40.0, "transmit power (channel.md default 23 dBm)"),
      choice("radio.pathloss", "tr37885-urban", {"tr37885-highway", "tr37885-urban", "tr36885-b1", "freespace"}, "path-loss model"),
      choice("radio.link_state", "geometry", {"geometry", "probability", "los"}, "LOS/NLOSv/NLOS from the scene's geometry, the 3GPP probabilities, or always LOS"),
      boolean("radio.shadowing", true, "correlated log-normal shadowing"),
      boolean("radio.fading", false, "Rayleigh fading per packet"),
      choice("radio.mac", "tdma", radio::mac_names(), "data-plane MAC: " + registry_help(radio::registered_macs())),  // the registry's
      integer("radio.mcs", 7, 0, 28, "LTE-V2X MCS of the PER curve (table has 4, 5, 7, 9, 11)"),
      choice("radio.per_model", "auto", radio::per_model_names(),
             "data-plane receiver: auto = the MAC's own (csma: the 802.11p receiver validated against Sepulcre et al. 2021, Goubet et al.'s FER table "
             "with the preamble lock and decoding over segments; tdma, sps: the radio.mcs curve); logistic = the radio.mcs curve for every MAC "
             "(the model before auto); goubet = Goubet et al.'s 802.11p FER table"),
      dbl("radio.domain_radius_m", 150.0, 0.0, 5000.0, "RSU scheduling domain radius R/2 (plus the speed-limit guard band)", true),
      choice("rsu", "auto", {},
             "where the scheduler runs: auto | junction | cluster_head | none | a list. Built-in scenarios: the junction's RSU, or the ego as cluster head; "
             "auto = junction when there is one near the conflict point. --sumocfg runs: auto/junction = an RSU at each traffic-light junction; "
             "none = no RSU, every equipped vehicle runs distributed AutoCast; a list = RSUs exactly there, items separated by ';' "
             "(quote it in a shell), each a junction id (C), map coordinates x,y in metres (120.5,80) or geo:LAT,LON in degrees "
             "(geo:48.137,11.575; needs a geo-referenced network); vehicles outside every RSU domain run distributed AutoCast (cluster.cell_m)"),
      dbl("cluster.cell_m", 0.0, 0.0, 100000.0,
          "distributed AutoCast (chapter 4 §4.5): side R of the grid cells (cell (i,j) on channel (i+j) mod 2), the sharing region's diameter "
          "(radius R/2 + guard around the leader where it was elected); 0 = 2 x radio.domain_radius_m (the chapter's R/2 domain)"),
      // Constants that change results, named (defaults: the values the code had inline).
      integer("interval_ms", 100, 10, 1000, "AutoCast decision interval T_d: control plane, schedule, data plane and planning run this often"),
      dbl("overtake.clearance_m", 2.0, 0.0, 20.0, "overtaking: gap to the parked vehicle at both ends of the pass"),
      dbl("overtake.ramp_s", 1.2, 0.0, 10.0, "overtaking: duration of each lane change (at the ego's speed)"),
      dbl("overtake.min_ramp_m", 12.0, 0.0, 200.0, "overtaking: shortest lane-change length"),
      // An actor with sync = "ego" (the red-light runner, planner/arrival_sync.h), in the modes that drive actors.
      dbl("sync.gain", 2.0, 0.0, 100.0, "sync = \"ego\": acceleration (m/s^2) per second by which the actor's time to its conflict point differs from the ego's + delta_s (late: speeds up, early: brakes)"),
      dbl("sync.hold_m", 25.0, 0.0, 1000.0, "sync = \"ego\": within this distance of its conflict point the actor drives at its base speed and never brakes"),
      dbl("sync.ego_floor_ratio", 0.5, 0.0, 1.0, "sync = \"ego\": the ego's time to the point is its distance / max(its speed, this x its route speed): an ego that slows to this share is met all the same; a standing one slows the actor, which still reaches sync.hold_m", true),
      dbl("sync.max_speed_ratio", 1.5, 1.0, 10.0, "sync = \"ego\": the synchronised speed stays at most this times the actor's base speed"),
      dbl("outcome.ttc_s", 1.5, 0.0, 60.0, "min time-to-collision at or below which a run without contact is a near miss (FHWA SSAM's 1.5 s)"),
      dbl("outcome.pet_s", 1.5, 0.0, 60.0, "post-encroachment time at or below which a run without contact is a near miss"),
      dbl("outcome.block_ahead_m", 10.0, 0.0, 200.0, "deadlock: a stopped vehicle this close ahead of the other blocks it"),
      dbl("outcome.settle_after_crash_s", 1.0, 0.0, 60.0, "the run goes on this long after a crash, then stops"),
      dbl("outcome.clear_past_conflict_m", 20.0, 0.0, 500.0, "ego and collider both this far past the conflict point: the run stops"),
      dbl("outcome.route_end_margin_m", 1.0, 0.0, 100.0, "a driven actor this close to its route's end has arrived"),
      dbl("background_min_gap_m", 2.0, 0.0, 50.0, "SUMO minGap of every vType (matters for the SUMO-driven background)"),
      dbl("lidar.rotation_hz", 10.0, 0.0, 50.0, "LiDAR frames per second (one frame per revolution)", true),
      dbl("lidar.noise_m", 0.02, 0.0, 5.0, "Gaussian range noise sigma (datasheet ~2 cm)"),
      dbl("lidar.dropout", 0.0, 0.0, 0.99, "probability that a return is lost"),
      choice("lidar.phase", "aligned", {"aligned", "random"},
             "aligned = every LiDAR completes a frame at t = 0, T, 2T, ...; random = each offset by a uniform draw in [0, T) (seed, vehicle)"),
      dbl("perception.drivable_cell_m", 0.25, 0.05, 2.0, "drivable-map raster cell"),
      dbl("perception.drivable_margin_m", 0.5, 0.0, 5.0, "lanes widened by this on both sides in the drivable map (kerbs)"),
      integer("perception.steady_min_hits", 4, 1, 100, "a track's velocity counts only after this many frames"),
      dbl("perception.steady_sigma_ratio", 0.5, 0.0, 10.0, "... and when its sigma is below this share of its magnitude"),
      dbl("perception.steady_covered_ratio", 0.5, 0.0, 10.0, "... and when the track covered this share of the distance it implies"),
      dbl("relevance_slack_s", 3.0, 0.0, 60.0, "timing slack of r(i,k),j: k may be this much early or late"),
      dbl("cooperation.parked_trajectory_s", 5.0, 0.0, 60.0, "a parked vehicle broadcasts its pose held this long", true),
      dbl("fusion.inbox_lifetime_s", 1.5, 0.0, 60.0, "a received object is dropped when older than this"),
      dbl("fusion.duplicate_gate_m", 1.5, 0.0, 20.0, "a received object this close to an own track is that track"),
      dbl("rsu.height_m", 5.0, 0.0, 100.0, "RSU antenna height"),
      dbl("rsu.max_offset_m", 60.0, 0.0, 5000.0, "a junction farther than this from the conflict point gets no RSU"),
      dbl("radio.bandwidth_mhz", 10.0, 0.0, 1000.0, "noise bandwidth of the link budget (LTE-V2X 10 MHz)", true),
      dbl("radio.guard_speed_mps", 17.9, 0.0, 100.0, "speed limit behind the domain's guard band (speed x T_d; 40 mph)"),
      dbl("planner.moving_speed_mps", 2.5, 0.0, 50.0, "slower objects are static obstacles, not movers (parked trucks seen as fragments jitter)"),
      dbl("planner.clearance_m", 0.3, 0.0, 5.0, "hard clearance around obstacles beyond half the body width (controller tracking error)"),
      dbl("planner.horizon_s", 8.0, 0.0, 60.0, "how far ahead the planner predicts other road users for conflicts (the AutoCast A* agent looks a few seconds ahead; relevance_horizon_s is the control plane's)", true),
      dbl("planner.time_margin_s", 1.0, 0.0, 20.0, "yield at a conflict unless first by this much"),
      dbl("planner.conflict_hold_s", 1.5, 0.0, 20.0, "a conflict that stops being predicted is held this long at its place (the 1.5 s PET near-miss threshold: no re-entry sooner)"),
      dbl("planner.road_overhang_m", 0.45, 0.0, 5.0, "how far a planned body may overhang the road's edge (kerb side): the path's centre keeps half the width minus this from the edge"),
      dbl("planner.crawl_speed_mps", 1.5, 0.0, 10.0, "with no way on at full clearance, creep on without planner.clearance_m at up to this speed (0 = never)"),
      dbl("planner.lane_change_s", 4.0, 0.1, 60.0, "a lane change the route needs (--set ego on a SUMO route: on-ramp, exit or turn lane) moves across over this time at the target speed, from the start of the edge"),
      dbl("planner.lane_change_drift_mps", 3.0, 0.0, 50.0, "while such a lane change waits for a gap, the ego drives this much slower than the target lane's car it gives way to"),
      dbl("planner.stop_margin_m", 2.0, 0.0, 50.0, "a planner yielding at a conflict stops this far (along its path) before the conflict's onset"),
      dbl("planner.stop_decel_mps2", 2.0, 0.1, 20.0, "deceleration of planned stops (conflicts, route end): comfortable, as the A* agent's 2 m/s^2 acceleration; a stop closer than that allows brakes harder, up to planner.max_brake_mps2"),
      // Fault injection (mode autocast); every one a sweep axis. Defaults: no fault.
      dbl("fault.control_loss", 0.0, 0.0, 1.0, "share of control messages (trajectories, object maps) lost on top of the channel"),
      dbl("fault.schedule_loss", 0.0, 0.0, 1.0, "share of schedule broadcasts lost on top of the channel (a sender without it stays silent)"),
      choice("fault.rsu_down_s", "", {}, "RSU outage window FROM:TO in seconds (e.g. 2:5): no maps heard, no schedule, nothing shared; empty = none"),
      dbl("fault.lidar_failure", 0.0, 0.0, 1.0, "chance that a vehicle's LiDAR is dead for the whole run (drawn per vehicle; never the ego's)"),
      dbl("fault.pose_sigma_m", 0.0, 0.0, 50.0, "senders' self-localisation error: Gaussian sigma of the pose they share objects with"),
      dbl("fault.yaw_sigma_deg", 0.0, 0.0, 90.0, "... and of its heading"),
      // Misbehaving senders (mode autocast, README "Attacks"); default: nobody misbehaves.
      choice("attack.kind", "none", {"none", "phantom", "withhold", "shift"},
             "what the attackers do: phantom = add fake cars on the ego's route; withhold = never share attack.target; shift = share attack.target displaced by attack.shift_m"),
      choice("attack.sender", "", {}, "comma-separated scenario actors that misbehave: actor ids (occluder, occluder_2) or role:occluder / role:collider (every actor of the role); never the ego"),
      dbl("attack.share", 0.0, 0.0, 1.0, "chance that a background vehicle misbehaves (drawn per vehicle with the run seed)"),
      choice("attack.target", "collider", {"collider", "all"}, "withhold / shift: the attacker's tracks of the collider (ground truth: the worst case) or all of them"),
      dbl("attack.shift_m", 5.0, 0.0, 100.0, "shift: displacement, backwards along a mover's velocity (it seems to arrive later), away from the ego for a static object"),
      integer("attack.phantoms", 1, 1, 20, "phantom: fake cars per attacker"),
      dbl("attack.phantom_ahead_m", 30.0, 0.0, 500.0, "phantom: the first stands this far along the ego's broadcast trajectory from where the ego was when the attacker first heard it"),
      dbl("attack.phantom_spacing_m", 8.0, 0.0, 100.0, "phantom: further ones this much farther along the ego's route"),
      dbl("attack.phantom_length_m", 4.6, 0.5, 30.0, "phantom: its body (a sedan), points every 0.2 m on its sides"),
      dbl("attack.phantom_width_m", 1.9, 0.5, 10.0, "..."),
      dbl("attack.phantom_height_m", 1.5, 0.2, 10.0, "..."),
      // Plausibility defence at the ego's fusion (README "Attacks"); off by default.
      boolean("defense.plausibility", false, "reject a received object inside space the ego sees as free, or that witnesses contradict"),
      dbl("defense.support_m", 3.0, 0.0, 20.0, "an own track, or another sender's object, this close to a received object's centre supports it"),
      integer("defense.witnesses", 1, 1, 20, "contradicting witnesses needed to reject: other senders who should see the spot, report objects around it and none at it"),
      integer("defense.free_rays", 10, 1, 100000, "the ego's own LiDAR rays through a received object's volume, with no return inside it, that make its spot free space"),
      dbl("defense.ground_clear_m", 0.3, 0.0, 5.0, "... that volume starts this far above the object's lowest point (ground returns)"),
      dbl("defense.around_m", 10.0, 0.0, 200.0, "a witness reporting an object this close to the spot observes its area (contradicts when it reports none at the spot)"),
      // ETSI collective perception (mode cpm, sim/cpm.h): TS 103 324 V2.1.1's generation rules and message.
      choice("cpm.mac", "csma", {"csma", "sps"}, "mode cpm: the MAC the CPMs go out on (802.11p CSMA/CA, or LTE-V2X mode 4 SPS); radio.mac is AutoCast's"),
      dbl("cpm.check_ms", 100.0, 1.0, 10000.0, "mode cpm: T_GenCpm, how often each vehicle checks the generation rules (at decision intervals)"),
      dbl("cpm.position_m", 4.0, 0.0, 1000.0, "mode cpm: an object is included again when it moved more than this since its last inclusion"),
      dbl("cpm.speed_mps", 0.5, 0.0, 100.0, "mode cpm: ... or its speed changed by more than this"),
      dbl("cpm.heading_deg", 4.0, 0.0, 180.0, "mode cpm: ... or its heading by more than this"),
      dbl("cpm.max_gap_ms", 1000.0, 0.0, 60000.0, "mode cpm: ... or this long passed (T_GenCpmMax)"),
      dbl("cpm.person_max_gap_ms", 500.0, 0.0, 60000.0, "mode cpm: persons (boxes of at most 1.2 m x 1.2 m: we have no classifier) are included when new or after this long"),
      dbl("cpm.sensor_info_ms", 1000.0, 0.0, 60000.0, "mode cpm: the sensor information container is added when it was last sent this long ago"),
      integer("cpm.mtu_bytes", 1100, 100, 65535, "mode cpm: a CPM larger than this is segmented (at most 8 segments; objects that do not fit wait for the next check)"),
      integer("cpm.overhead_bytes", 0, 0, 2000, "mode cpm: lower layers' bytes added to every segment on air (GeoNetworking, BTP, security, MAC); 0 = the UPER message only, as AutoCast's object payloads"),
      boolean("planner.use_trajectories", false, "planners also yield to the trajectories other vehicles broadcast (cooperative awareness), not only to objects"),
      dbl("planner.max_brake_mps2", 6.0, 0.0, 20.0, "braking limit of the controller and of the reaction-time bookkeeping", true),
      // Execution (changes no result; not part of the run's parameters or id).
      execution(integer("threads", 0, 0, 256,
                        "worker threads of the per-vehicle stages (sensing, object maps); 0 = the machine's cores (sweep --jobs J: cores / J each); results are the same for every value")),
  };
  return schema;
}

std::string param_range(const ParamSpec& spec) {
  switch (spec.type) {
    case ParamType::kBool: return "true|false";
    case ParamType::kString: {
      std::string out;
      for (const auto& c : spec.choices) out += (out.empty() ? "" : "|") + c;
      return out.empty() ? "any text" : out;
    }
    case ParamType::kInt:
    case ParamType::kDouble: {
      // Appended piece by piece: GCC 12 gives a false -Wrestrict on `"literal" + std::string` here.
      std::string out = spec.max >= 1e299 ? (spec.min_exclusive ? "> " : ">= ") : (spec.min_exclusive ? "(" : "[");
      out.append(param_to_string(ParamValue{spec.min}));
      if (spec.max < 1e299) {
        out.append(", ");
        out.append(param_to_string(ParamValue{spec.max}));
        out.append("]");
      }
      return out;
    }
  }
  return "";
}

const ParamSpec* find_param(const std::string& key) {
  for (const auto& s : param_schema())
    if (s.key == key) return &s;
  return nullptr;
}

std::string param_to_string(const ParamValue& v) {
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
  if (const double* d = std::get_if<double>(&v)) {
    char buf[32];  // shortest text that round-trips, so 0.1 prints as 0.1
    auto [end, ec] = std::to_chars(buf, buf + sizeof buf, *d);
    return std::string(buf, ec == std::errc() ? end : buf);
  }
  return std::get<std::string>(v);
}

Status check_param(const ParamSpec& spec, const ParamValue& value, const std::string& where) {
  auto fail = [&](const std::string& what) {
    return Status(Error{where + ": " + spec.key + " = " + param_to_string(value) + ": expected " + what});
  };
  switch (spec.type) {
    case ParamType::kBool:
      if (!std::holds_alternative<bool>(value)) return fail(type_name(spec.type));
      return ok_status();
    case ParamType::kString: {
      const auto* s = std::get_if<std::string>(&value);
      if (!s) return fail(type_name(spec.type));
      if (spec.choices.empty()) return ok_status();
      for (const auto& c : spec.choices)
        if (c == *s) return ok_status();
      std::string list;
      for (const auto& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
      return fail("one of " + list);
    }
    case ParamType::kInt:
    case ParamType::kDouble: {
      double x;
      if (const auto* i = std::get_if<std::int64_t>(&value)) {
        x = static_cast<double>(*i);
      } else if (const double* d = std::get_if<double>(&value); d && spec.type == ParamType::kDouble) {
        x = *d;
      } else {
        return fail(type_name(spec.type));
      }
      if (!std::isfinite(x) || x < spec.min || (spec.min_exclusive && x == spec.min) || x > spec.max)
        return fail(std::string(type_name(spec.type)) + " " + range_text(spec));
      return ok_status();
    }
  }
  return ok_status();
}

Expected<ParamValue> parse_param(const ParamSpec& spec, const std::string& text, const std::string& where) {
  auto fail = [&](const std::string& what) {
    return Expected<ParamValue>(Error{where + ": " + spec.key + " = '" + text + "': expected " + what});
  };
  ParamValue v;
  switch (spec.type) {
    case ParamType::kBool:
      if (text == "true" || text == "1") v = true;
      else if (text == "false" || text == "0") v = false;
      else return fail(type_name(spec.type));
      break;
    case ParamType::kInt: {
      std::int64_t i{};
      auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), i);
      if (ec != std::errc() || p != text.data() + text.size()) return fail(type_name(spec.type));
      v = i;
      break;
    }
    case ParamType::kDouble: {
      double d{};  // from_chars: locale-independent, whole string must parse
      auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), d);
      if (ec != std::errc() || p != text.data() + text.size()) return fail(type_name(spec.type));
      v = d;
      break;
    }
    case ParamType::kString:
      v = text;
      break;
  }
  if (auto st = check_param(spec, v, where); !st) return st.error();
  return v;
}

Params::Params() {
  for (const auto& s : param_schema()) values_[s.key] = s.default_value;
}

Status Params::set(const std::string& key, const ParamValue& value, const std::string& where) {
  const ParamSpec* spec = find_param(key);
  if (!spec) return Error{where + ": unknown parameter '" + key + "' (autocast scenarios lists them)"};
  ParamValue v = value;
  if (spec->type == ParamType::kDouble)
    if (const auto* i = std::get_if<std::int64_t>(&value)) v = static_cast<double>(*i);
  AC_TRY(check_param(*spec, v, where));
  values_[key] = v;
  return ok_status();
}

Status Params::set_text(const std::string& key, const std::string& text, const std::string& where) {
  const ParamSpec* spec = find_param(key);
  if (!spec) return Error{where + ": unknown parameter '" + key + "' (autocast scenarios lists them)"};
  AC_ASSIGN_OR_RETURN(values_[key], parse_param(*spec, text, where));
  return ok_status();
}

Status Params::apply_assignment(const std::string& assignment, const std::string& where) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    return Error{where + ": '" + assignment + "': expected key=value"};
  return set_text(assignment.substr(0, eq), assignment.substr(eq + 1), where);
}

double Params::get_double(const std::string& key) const {
  const auto& v = values_.at(key);
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return std::get<double>(v);
}
std::int64_t Params::get_int(const std::string& key) const { return std::get<std::int64_t>(values_.at(key)); }
bool Params::get_bool(const std::string& key) const { return std::get<bool>(values_.at(key)); }
const std::string& Params::get_string(const std::string& key) const { return std::get<std::string>(values_.at(key)); }

std::string Params::to_json() const {
  std::string out = "{";
  for (const auto& [k, v] : values_) {
    if (const ParamSpec* spec = find_param(k); spec && !spec->affects_results) continue;
    if (out.size() > 1) out += ",";
    out += "\"" + k + "\":";
    if (std::holds_alternative<std::string>(v)) out += "\"" + std::get<std::string>(v) + "\"";
    else out += param_to_string(v);
  }
  return out + "}";
}

}  // namespace autocast::scenarios
