#include "sim/clusters.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>

namespace autocast::sim {

GridCell cell_of(const Eigen::Vector2d& p, double cell_m) {
  return {static_cast<std::int64_t>(std::floor(p.x() / cell_m)), static_cast<std::int64_t>(std::floor(p.y() / cell_m))};
}

Eigen::Vector2d cell_center(GridCell c, double cell_m) {
  return {(static_cast<double>(c.i) + 0.5) * cell_m, (static_cast<double>(c.j) + 0.5) * cell_m};
}

int channel_of(GridCell c) { return static_cast<int>(((c.i + c.j) % 2 + 2) % 2); }

std::vector<int> ClusterStep::members(int region) const {
  std::vector<int> out;
  for (const auto& [slot, r] : region_of)
    if (r == region) out.push_back(slot);
  return out;  // the map is ordered by slot
}

ClusterStep update_clusters(ClusterState& state, std::span<const ClusterVehicle> vehicles_in, std::span<const Eigen::Vector2d> rsus,
                            double rsu_reach_m, const ClusterConfig& config, Time now) {
  ClusterStep step;
  // Slot order, and only the vehicles no RSU serves (RSU domains first).
  std::vector<ClusterVehicle> vehicles;
  for (const ClusterVehicle& v : vehicles_in)
    if (std::none_of(rsus.begin(), rsus.end(), [&](const Eigen::Vector2d& r) { return (v.position - r).norm() <= rsu_reach_m; }))
      vehicles.push_back(v);
  std::sort(vehicles.begin(), vehicles.end(), [](const ClusterVehicle& a, const ClusterVehicle& b) { return a.slot < b.slot; });
  const double reach = config.reach_m();
  const auto find = [&](int slot, VehicleId id) -> const ClusterVehicle* {
    for (const ClusterVehicle& v : vehicles)
      if (v.slot == slot && v.vehicle == id) return &v;
    return nullptr;
  };

  // Hand-over: a region whose leader is gone (left, unequipped, in an RSU domain) or out of it.
  std::vector<Region> alive;
  for (const Region& r : state.regions) {
    const ClusterVehicle* l = find(r.leader, r.leader_vehicle);
    if (l && (l->position - r.center).norm() <= reach) alive.push_back(r);
    else step.dissolved.push_back(r);
  }
  state.regions = std::move(alive);

  // Elections, cell by cell in (i, j) order, among the vehicles no region covers.
  const auto covered = [&](const ClusterVehicle& v) {
    return std::any_of(state.regions.begin(), state.regions.end(),
                       [&](const Region& r) { return (v.position - r.center).norm() <= reach; });
  };
  std::set<GridCell> with_region;
  for (const Region& r : state.regions) with_region.insert(r.cell);
  std::map<GridCell, std::vector<const ClusterVehicle*>> uncovered;
  for (const ClusterVehicle& v : vehicles)
    if (!covered(v)) uncovered[cell_of(v.position, config.cell_m)].push_back(&v);
  for (const auto& [cell, candidates] : uncovered) {
    if (with_region.contains(cell)) continue;
    const Eigen::Vector2d mid = cell_center(cell, config.cell_m);
    const ClusterVehicle* best = nullptr;
    for (const ClusterVehicle* v : candidates) {
      if (covered(*v)) continue;  // by a region elected in an earlier cell this interval
      if (!best || (v->position - mid).norm() < (best->position - mid).norm()) best = v;  // candidates in slot order
    }
    if (!best) continue;
    Region r{state.next_id++, best->slot, best->vehicle, best->position, cell, channel_of(cell), now};
    state.regions.push_back(r);
    with_region.insert(cell);
    step.elected.push_back(r.id);
  }

  // Membership: leaders their own region; everyone else the nearest centre in reach.
  for (const Region& r : state.regions) step.region_of[r.leader] = r.id;
  for (const ClusterVehicle& v : vehicles) {
    if (step.region_of.contains(v.slot)) continue;
    std::optional<int> best;
    double best_d = reach;
    for (const Region& r : state.regions) {  // by id: on a tie the older region keeps the vehicle
      const double d = (v.position - r.center).norm();
      if (d < best_d || (d == best_d && !best)) {
        best = r.id;
        best_d = d;
      }
    }
    if (best) step.region_of[v.slot] = *best;
  }
  return step;
}

}  // namespace autocast::sim
