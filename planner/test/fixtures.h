// Synthetic roads for the planner tests and benchmark: a straight one-lane-each-way road, a four-way
// junction, and track helpers.
#pragma once

#include <cmath>
#include <string>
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

inline Lane make_lane(const std::string& id, const std::vector<Eigen::Vector2d>& pts, bool internal = false) {
  Lane l;
  l.id = id;
  l.edge = id.substr(0, id.rfind('_'));
  l.width_m = kLaneWidth;
  l.internal = internal;
  for (const auto& p : pts) l.shape.emplace_back(p.x(), p.y(), 0.0);
  return l;
}

// A 60 m x 60 m four-way junction centred at the origin: four 30 m arms with one lane each way,
// a junction box of +-6.4 m, and internal lanes straight, left (radius 8 m) and right (4.8 m) from
// every arm. Arm k ("W", "S", "E", "N") is the western arm (traffic driving east) rotated by k * 90 deg.
inline RoadNetwork four_way() {
  RoadNetwork net;
  const char* arm[] = {"W", "S", "E", "N"};
  auto rot = [](int k, Eigen::Vector2d p) {
    const double a = k * kPi / 2;
    return Eigen::Vector2d(std::cos(a) * p.x() - std::sin(a) * p.y(), std::sin(a) * p.x() + std::cos(a) * p.y());
  };
  for (int k = 0; k < 4; ++k) {
    const std::string a = arm[k];
    net.lanes.push_back(make_lane(a + "_in_0", {rot(k, {-30, -1.6}), rot(k, {-6.4, -1.6})}));
    net.lanes.push_back(make_lane(a + "_out_0", {rot(k, {-6.4, 1.6}), rot(k, {-30, 1.6})}));
    net.lanes.push_back(make_lane(":J_" + a + "_s_0", {rot(k, {-6.4, -1.6}), rot(k, {6.4, -1.6})}, true));
    std::vector<Eigen::Vector2d> left, right;
    for (int i = 0; i <= 12; ++i) {
      const double t = (kPi / 2) * i / 12;
      left.push_back(rot(k, {-6.4 + 8 * std::sin(t), 6.4 - 8 * std::cos(t)}));
      right.push_back(rot(k, {-6.4 + 4.8 * std::sin(t), -6.4 + 4.8 * std::cos(t)}));
    }
    net.lanes.push_back(make_lane(":J_" + a + "_l_0", left, true));
    net.lanes.push_back(make_lane(":J_" + a + "_r_0", right, true));
  }
  net.min_xy = {-30, -30};
  net.max_xy = {30, 30};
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
