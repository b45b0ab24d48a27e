// Synthetic road networks and traffic for perception tests, benchmarks and `autocast lidar --synthetic`:
// a four-way intersection (optionally with corner buildings), a Manhattan grid, vehicles placed on lanes
// from a seeded stream, and a red-light-like occlusion layout. Plain values, no SUMO.
#pragma once

#include <cstdint>
#include <string>

#include "sim/core/road_network.h"
#include "sim/core/status.h"
#include "sim/core/world.h"

namespace autocast::perception::synthetic {

struct Scene {
  RoadNetwork net;
  WorldSnapshot world;
};

// Two four-lane roads (two lanes each way, 3.2 m) crossing at the origin, arms of arm_m, a square
// junction; four 20 m tall corner blocks set back 6 m from the kerbs when buildings is true.
RoadNetwork cross_network(double arm_m = 100.0, bool buildings = true);
// n x n blocks of block_m, one lane each way on every street, a building on every block.
RoadNetwork grid_network(int n = 3, double block_m = 80.0);

// count vehicles on random car lanes (no overlaps, mixed classes: ~70% cars, trucks, buses, bicycles),
// ids 0..count-1 in order, from RngStream(seed, "synthetic", 0).
WorldSnapshot place_vehicles(const RoadNetwork& net, int count, std::uint64_t seed);

// Red-light layout on cross_network (two lanes each way): ego (id 0) waiting to turn left in the inner
// north-bound lane of the south arm, an occluder truck (id 1) in the outer lane beside and ahead of it,
// a collider (id 2) approaching from the east arm, collider_distance_m from the junction centre (the
// conflict point), plus background cars (ids 3, 4).
Scene red_light(double collider_distance_m = 40.0);

// By name: "cross", "grid", "red_light". Error names the value and the accepted names.
Expected<Scene> by_name(const std::string& name, int vehicles, std::uint64_t seed);

}  // namespace autocast::perception::synthetic
