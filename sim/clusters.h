// Distributed AutoCast (chapter 4, §4.5): where no RSU serves a vehicle, the map is cut into a grid
// of R x R cells, neighbouring cells use alternating channels (cell (i, j) uses channel (i + j) mod 2,
// a checkerboard), and a cluster leader elected among a cell's vehicles schedules a sharing region
// centred where the leader stood when it was elected, of radius R/2 plus the guard band (the
// chapter's scheduling domain, §4.2.1). This stage only decides who leads which region and who
// belongs where; the leader then does what an RSU does (sim/rsu.h), on its region's channel.
//
// Our rules, where the chapter is silent (it names no election rule):
// - The grid is anchored at the map frame's origin: cell (i, j) = (floor(x / R), floor(y / R)).
// - A vehicle within an RSU's domain (rsu_reach_m of some RSU) belongs to the RSU, never to a region.
// - Election: in a cell with no region (a region belongs to the cell of its centre) whose vehicles
//   no region covers, the uncovered vehicle nearest the cell's centre leads (ties: the lower slot).
//   Nearest the centre makes the R/2 circle cover as much of its cell as it can, and every vehicle
//   can work it out from positions alone (AutoCast vehicles localise to ~10 cm, §4.5).
// - One region per cell, so co-channel regions are at least a cell apart at election.
// - A region lives until its leader leaves it (farther than R/2 + guard from the centre), leaves the
//   network or the equipped fleet, or enters an RSU's domain; then it is dissolved and, in the same
//   interval, its cell elects again among the vehicles left uncovered.
// - Membership: a leader belongs to its own region; any other vehicle to the region with the nearest
//   centre within R/2 + guard (ties: the older region); a vehicle no region covers is in none.
#pragma once

#include <compare>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/core/ids.h"
#include "sim/core/time.h"

namespace autocast::sim {

struct ClusterConfig {
  double cell_m = 300.0;       // R: the grid's cell side = the sharing region's diameter
  double guard_m = 1.79;       // speed limit x T_d, as the RSU's domain
  double reach_m() const { return cell_m / 2 + guard_m; }
};

struct GridCell {
  std::int64_t i = 0, j = 0;
  auto operator<=>(const GridCell&) const = default;
};
GridCell cell_of(const Eigen::Vector2d& p, double cell_m);
Eigen::Vector2d cell_center(GridCell c, double cell_m);
int channel_of(GridCell c);  // (i + j) mod 2, in {0, 1} for negative cells too

// An equipped vehicle present at this interval.
struct ClusterVehicle {
  int slot = 0;              // its sensor slot (the tie-breaker)
  VehicleId vehicle;         // who holds the slot: a slot reused by another vehicle is not the leader
  Eigen::Vector2d position{0, 0};
};

struct Region {
  int id = 0;                // increasing in election order, never reused
  int leader = 0;            // slot
  VehicleId leader_vehicle;
  Eigen::Vector2d center{0, 0};  // the leader's position when it was elected
  GridCell cell;             // of the centre: fixes the channel for the region's life
  int channel = 0;
  Time elected{};
  bool operator==(const Region&) const = default;
};

// The regions alive between intervals (owned by the run loop).
struct ClusterState {
  std::vector<Region> regions;  // by id
  int next_id = 0;
};

struct ClusterStep {
  std::vector<Region> dissolved;  // this interval: their leaders left (their state goes)
  std::vector<int> elected;       // ids of the regions elected this interval
  std::map<int, int> region_of;   // slot -> region id; vehicles in an RSU domain or uncovered are absent
  std::vector<int> members(int region) const;  // slots of a region's members, ascending (leader included)
};

// One interval: dissolve, elect, assign. `rsus` are the fixed RSUs' positions; a vehicle within
// rsu_reach_m of one is the RSU's. Deterministic: the result depends on the values only, not on the
// order of `vehicles`.
ClusterStep update_clusters(ClusterState& state, std::span<const ClusterVehicle> vehicles, std::span<const Eigen::Vector2d> rsus,
                            double rsu_reach_m, const ClusterConfig& config, Time now);

// A region of a run, for its output: who led it where, on which channel, how long, what it did.
struct RegionRecord {
  int id = 0;
  std::string leader;           // SUMO id
  double x_m = 0.0, y_m = 0.0;  // centre
  GridCell cell;
  int channel = 0;
  double elected_s = 0.0;
  std::optional<double> dissolved_s;  // empty: alive at the end
  long long scheduled = 0;      // (object, receiver) pairs its schedules named
  long long delivered = 0;      // ... that arrived
  bool operator==(const RegionRecord&) const = default;
};

}  // namespace autocast::sim
