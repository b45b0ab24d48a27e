// Small builders shared by the perception tests: flat open ground, vehicles of given class and size.
#pragma once

#include <cmath>
#include <cstdio>
#include <memory>

#include <gtest/gtest.h>

#include "perception/scene.h"
#include "sim/core/road_network.h"
#include "sim/core/world.h"

namespace autocast::perception::testing {

// A flat square plaza (one junction polygon, no lanes) of +-half_m: ground at z = 0, all drivable.
inline RoadNetwork plaza(double half_m = 150.0) {
  RoadNetwork net;
  net.junctions.push_back(Junction{"plaza", {0, 0}, {{-half_m, -half_m}, {half_m, -half_m}, {half_m, half_m}, {-half_m, half_m}}});
  net.min_xy = {-half_m, -half_m};
  net.max_xy = {half_m, half_m};
  return net;
}

inline VehicleState vehicle(int id, VehicleClass c, double x, double y, double heading, double L, double W, double H) {
  VehicleState v;
  v.id = VehicleId{id};
  char name[24];
  std::snprintf(name, sizeof name, "v%d", id);
  v.name = name;
  v.vclass = c;
  v.length_m = L;
  v.width_m = W;
  v.height_m = H;
  v.pose = {x, y, heading};
  return v;
}

inline std::unique_ptr<Scene> make_scene(const RoadNetwork& net, const WorldSnapshot& w) {
  auto s = Scene::build(net);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  auto st = (*s)->update(w);
  EXPECT_TRUE(st.ok()) << (st.ok() ? "" : st.error().message);
  return std::move(*s);
}

}  // namespace autocast::perception::testing
