// Scenario files: a TOML file per scenario (actors, vTypes, parameters) next to committed SUMO plain
// XML, loaded into a typed, validated value. The start positions of moving actors are not in the file:
// the run derives them from the timing parameters (ego_lead_s, delta_s, speeds) and the network.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "scenarios/params.h"
#include "scenarios/run_config.h"
#include "sim/core/digest.h"
#include "sim/core/status.h"
#include "sim/core/world.h"

namespace autocast::scenarios {

struct VTypeSpec {
  std::string id;
  std::string sumo_vclass = "passenger";
  double length_m = 4.6;
  double width_m = 1.9;
  double height_m = 1.5;
  bool operator==(const VTypeSpec&) const = default;
};

// How an actor's start follows from the timing.
enum class Placement {
  kEgo,       // reaches the conflict point ego_lead_s after the start
  kCollider,  // reaches the conflict point delta_s after the ego
  kStatic,    // parked at position_m along its first lane
  kBehind,    // starts gap_m behind the actor it overtakes (front bumper to its rear); reaches the
              // conflict point when its speed takes it there
};

struct ActorSpec {
  std::string id;               // "ego", "collider", "occluder", "occluder_2", ...
  Role role = Role::kBackground;
  std::string vtype;
  std::vector<std::string> lanes;  // SUMO lane ids in driving order; junction lanes are found by the run
  Placement placement = Placement::kStatic;
  std::string speed_param;      // parameter holding the speed in km/h (moving actors)
  double speed_kmh = 0.0;       // its resolved value (0 for static actors)
  double position_m = 0.0;      // static: front bumper along the first lane; negative = from its end
  std::string overtake;         // id of an actor to pass through the lane to the left
  bool avoid = true;            // whether the actor reacts to what it perceives (modes single/autocast)
  bool keep_lane = false;       // never plans through the oncoming lane: brakes for what blocks its own
  double lateral_m = 0.0;       // static: moved this far to the left of its lane centre
  double gap_m = 0.0;           // behind: the start gap; a stream follower: bumper gap to the car ahead
  int follower = 0;             // 0: the actor itself; k > 0: the k-th car of its stream (count > 1)
  // "ego": the collider's speed follows the ego's predicted arrival (planner/arrival_sync.h), in the
  // modes that drive actors; "": it drives at its base speed. Never on its stream's followers.
  std::string sync;
  double heading_deg = 0.0;     // static: turned this far to the left about its rear bumper's centre
  // static, instead of position_m: its rear bumper this far past the end of its lane, straight on
  // (into the junction); < 0: not used.
  double past_end_m = -1.0;
  // A stream (count > 1 on the collider): false, its followers start behind it, each one length +
  // gap_m behind the one ahead; true, the reference's source: they enter at the collider's start
  // point, one every gap_m / speed (gap_m from centre to centre), however long the road before it.
  bool source = false;
  bool operator==(const ActorSpec&) const = default;
};

enum class ConflictKind {
  kCrossing,   // where the ego's and the collider's paths cross
  kLaneEntry,  // where the ego's body first enters the collider's lane (overtaking)
  kAbeam,      // where the ego's centre is abeam the centre of the vehicle it overtakes (overtaking)
};

struct BackgroundSpec {
  std::vector<std::string> edges;  // route of the stream
  // Every route the background uses, in turn (arrival n takes routes[n % size]); from the file's
  // `routes` (each a space-separated edge list), else just `edges`.
  std::vector<std::vector<std::string>> routes;
  std::string vtype;
  bool operator==(const BackgroundSpec&) const = default;
};

struct Scenario {
  std::string name;
  int nhtsa_number = 0;
  std::string description;
  std::filesystem::path file;            // the scenario TOML
  std::filesystem::path network_prefix;  // plain XML prefix (nod/edg/con/tll), or empty for a sumocfg run
  std::filesystem::path sumocfg;         // a user's .sumocfg (SUMO drives every vehicle)
  std::filesystem::path sumocfg_net;     // ... and the net-file it names
  ConflictKind conflict = ConflictKind::kCrossing;
  std::vector<VTypeSpec> vtypes;
  std::vector<ActorSpec> actors;         // occluder rows already expanded
  BackgroundSpec background;
  Params params;                         // resolved: schema defaults < file [params] < --set
  RunConfig config;                      // the same, typed: what the run reads
  std::vector<RsuSite> rsu_sites;        // rsu = a list, on a sumocfg run: where they stand (resolved on its network)
  std::vector<InputFile> inputs;         // every file the run reads, with its digest (sim/core/digest.h), in a fixed order

  // Re-derives `config` (and the actors' speeds) after `params` changed.
  Status resolve(const std::string& where = "--set");

  const VTypeSpec* find_vtype(const std::string& id) const;
  const ActorSpec* find_actor(const std::string& id) const;
};

// The stored name of a run of a user's .sumocfg: "sumocfg:" + its folder's name + "/" + its file name,
// so osm.sumocfg of two cities are told apart in tables (the run id tells them apart by content).
std::string sumocfg_scenario_name(const std::filesystem::path& sumocfg);
// Directory holding the built-in scenarios (AUTOCAST_SCENARIO_DIR overrides the compiled-in default).
std::filesystem::path scenario_dir();
// Names of the built-in scenarios (sub-directories with a scenario.toml), sorted.
std::vector<std::string> builtin_scenarios();

// Loads a built-in scenario by name, or a scenario TOML by path, and applies `--set key=value`
// assignments. Errors name the file, key and value.
Expected<Scenario> load_scenario(const std::string& name_or_path, const std::vector<std::string>& assignments = {});
// A scenario from a user's .sumocfg: no actors, SUMO drives everyone; in modes single, autocast and
// oracle a share of them (penetration, equipped_types) senses and takes part in AutoCast. Its files
// must exist (Error naming the missing one).
Expected<Scenario> sumocfg_scenario(const std::filesystem::path& sumocfg, const std::vector<std::string>& assignments = {});

// Runs netconvert on the plain XML (cached by content hash under the cache dir) and returns the
// .net.xml path. Safe against concurrent workers (write to a temp file, then rename).
Expected<std::filesystem::path> build_network(const std::filesystem::path& plain_xml_prefix);

}  // namespace autocast::scenarios
