// The SUMO bridge: libsumo in-process (no sockets). libsumo is a process-wide singleton, so there is
// ONE simulation per process: start() refuses a second while one is open, and parallel sweeps use
// worker processes, never threads. SUMO errors come back as Error values with SUMO's message.
//
// Background traffic is SUMO's own; scenario actors are placed by us every step with moveToXY and
// SUMO's safety checks off for them, so SUMO's omniscient car-following never hides an occlusion.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sim/core/road_network.h"
#include "sim/core/status.h"
#include "sim/core/time.h"
#include "sim/core/world.h"

namespace autocast::sim {

// SUMO's error messages in what it printed, one line: each "Error: ..." with its indented " In file
// '...'" / " At line/column L/C." lines joined to it, several errors joined by "; "; "" when none.
std::string fold_sumo_errors(const std::string& printed);

struct SumoOptions {
  std::filesystem::path net_file;   // a .net.xml (scenario runs), or
  std::filesystem::path sumocfg;    // a user's .sumocfg (background traffic only)
  Time step = Time::from_ms(20);    // traffic step
  std::uint64_t seed = 1;           // SUMO --seed
  std::vector<std::string> extra_args;
};

// Which of the scenario's SUMO polygons (its additional-files, e.g. the .poly.xml polyconvert writes from
// OpenStreetMap) are occluders, and how tall: a polygon whose type starts with one of `types` (polyconvert
// writes building, building.yes, building.house, ...) that is filled or a closed outline, with at least 3
// distinct points and a non-zero area, becomes an extruded Building. Height: its `height` param (metres,
// "12" or "12 m"), else `building:levels` x level_height_m, else default_height_m. Everything else
// (landuse.grass, amenity.parking, open lines) is scenery and blocks nothing.
struct BuildingRules {
  std::vector<std::string> types{"building"};  // type prefixes; empty = no polygon occludes
  double default_height_m = 10.0;
  double level_height_m = 3.0;                  // per OSM building:levels (issue 14)
};

struct VTypeDims {
  std::string sumo_vclass = "passenger";
  double length_m = 4.6;
  double width_m = 1.9;
  double height_m = 1.5;
  double min_gap_m = 2.0;  // SUMO minGap (car following of SUMO-driven vehicles)
};

class SumoTraffic {
 public:
  static Expected<std::unique_ptr<SumoTraffic>> start(const SumoOptions& options);
  ~SumoTraffic();
  SumoTraffic(const SumoTraffic&) = delete;
  SumoTraffic& operator=(const SumoTraffic&) = delete;

  // Lanes (with links), junctions and the buildings among the loaded polygons (BuildingRules). Errors
  // name the configuration, the polygon, the param and its value when a height or building:levels is not a number >= 0;
  // a building 0 m tall is left out (nothing to occlude).
  Expected<RoadNetwork> read_network(const BuildingRules& buildings = {}) const;

  Status add_vtype(const std::string& id, const VTypeDims& dims);
  // Registers an actor: a SUMO vehicle on `edges` that we place every step (safety checks off).
  // Actors get the lowest VehicleIds, in the order they are added. `later`: it enters only when first
  // placed (a source's stream car): SUMO gets the vehicle then, our id is reserved now.
  Status add_actor(const std::string& name, Role role, const std::string& vtype, const std::vector<std::string>& edges,
                   bool later = false);
  // Adds a background vehicle that SUMO drives (departs now on the best lane of its route's first edge,
  // at SUMO's departPos: "base" = its start, "random_free" = anywhere free along it).
  Status add_background(const std::string& name, const std::string& vtype, const std::vector<std::string>& edges,
                        const std::string& depart_pos = "base");
  // Sets where an actor is (centre of its body) and how fast it goes, applied on the next step().
  void place_actor(const std::string& name, const Pose2& center, double speed_mps);
  // Takes an actor out of the simulation (it reached the end of its path).
  Status remove_actor(const std::string& name);

  // A SUMO vehicle of the user's routes that becomes an actor once it departs (--set ego): call
  // before the first step; it gets VehicleId 0 and role `role` from its departure on, SUMO drives it
  // until take_over().
  void reserve(const std::string& name, Role role);
  // What the planner needs of a reserved vehicle that has departed: its lane now and the edges of its
  // route from there on (libsumo Vehicle::getRoute from getRouteIndex), its vType's maxSpeed.
  struct Route {
    std::string lane;
    std::vector<std::string> edges;
    double max_speed_mps = 0.0;
  };
  // From now on we place it every step like an actor (SUMO's car-following and lane changing off,
  // moveToXY keeping its route); it stays where it is until place_actor().
  Expected<Route> take_over(const std::string& name);

  // Advances one step and reads every vehicle (subscriptions) into the world snapshot.
  Status step();
  const WorldSnapshot& world() const { return world_; }
  Time now() const { return world_.time; }
  int vehicle_count() const { return static_cast<int>(world_.vehicles.size()); }

 private:
  SumoTraffic() = default;
  struct Actor {
    VehicleId id;
    Role role;
    std::string vtype;
    Pose2 pose;
    double speed_mps = 0.0;
    bool placed = false;
    bool removed = false;
    int keep_route = 2;  // moveToXY: 2 = map anywhere (scenario actors), 1 = onto its route (a taken-over vehicle)
    std::vector<std::string> later_edges = {};  // add_actor(later): its route, until SUMO has the vehicle
  };
  Status add_sumo_actor(const std::string& name, const std::string& vtype, const std::vector<std::string>& edges);
  VehicleId id_for(const std::string& name);
  Status read_world();

  Time step_{};
  std::string source_;  // the configuration or network SUMO loaded (for messages)
  std::map<std::string, VTypeDims> vtypes_;
  std::map<std::string, Actor> actors_;
  std::map<std::string, VehicleId> ids_;
  std::map<std::string, Role> reserved_;  // reserve(): SUMO vehicles that become actors
  int next_id_ = 0;
  int route_counter_ = 0;
  WorldSnapshot world_;
};

}  // namespace autocast::sim
