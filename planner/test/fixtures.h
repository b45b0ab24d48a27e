// Synthetic roads for the planner tests: a straight one-lane-each-way road and helpers.
#pragma once

#include <vector>

#include "perception/types.h"
#include "planner/grid.h"
#include "planner/reference_path.h"
#include "sim/core/road_network.h"

namespace autocast::planner::testing {

inline constexpr double kLaneWidth = 3.2;

// Eastbound lane "E0_0" at y = -1.6 (right-hand traffic), westbound "-E0_0" at y = +1.6, x in [0, length].
inline RoadNetwork two_lane_road(double length_m = 200.0) {
  RoadNetwork net;
  net.lanes.resize(2);
  net.lanes[0].id = "E0_0";
  net.lanes[0].edge = "E0";
  net.lanes[0].width_m = kLaneWidth;
  net.lanes[0].shape = {{0, -kLaneWidth / 2, 0}, {length_m, -kLaneWidth / 2, 0}};
  net.lanes[1].id = "-E0_0";
  net.lanes[1].edge = "-E0";
  net.lanes[1].width_m = kLaneWidth;
  net.lanes[1].shape = {{length_m, kLaneWidth / 2, 0}, {0, kLaneWidth / 2, 0}};
  net.min_xy = {0, -kLaneWidth};
  net.max_xy = {length_m, kLaneWidth};
  return net;
}

inline perception::Track make_track(int id, Eigen::Vector2d center, double length, double width, double heading,
                                    Eigen::Vector2d velocity, Time now, int truth = -1, bool shared = false) {
  perception::Track t;
  t.id = TrackId{id};
  t.box = OrientedBox2{center, length, width, heading};
  t.velocity_mps = velocity;
  t.heading_rad = heading;
  t.last_update = now;
  t.hits = 5;
  t.truth_vehicle = VehicleId{truth};
  t.shared = shared;
  return t;
}

}  // namespace autocast::planner::testing
