// Shared helpers for the stage tests (fleet, sensing, control plane, RSU, data plane, planning):
// plain vehicle states and worlds, and a fleet built from them. No SUMO, no scene.
#pragma once

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "perception/lidar.h"
#include "sim/core/world.h"
#include "sim/fleet.h"

namespace autocast::sim::testing {

inline SensorSlot slot(int s) { return SensorSlot{s}; }

inline VehicleState vehicle(int id, Role role, double x, double y, double heading = 0.0, double speed = 0.0) {
  VehicleState v;
  v.id = VehicleId{id};
  v.name = std::string("v").append(std::to_string(id));  // not "v" + ...: GCC 12 -Wrestrict false positive
  v.role = role;
  v.pose = Pose2{x, y, heading};
  v.speed_mps = speed;
  return v;
}

inline WorldSnapshot world_of(Time t, std::vector<VehicleState> vehicles) {
  WorldSnapshot w;
  w.time = t;
  w.vehicles = std::move(vehicles);
  return w;
}

// A fleet of `actors` scenario actors (slots 0..actors-1), default LiDAR, 100 ms frames, no phase.
inline Fleet actor_fleet(int actors, std::uint64_t seed = 7, bool random_phase = false) {
  Fleet f(perception::LidarConfig{}, seed, Time::from_ms(100), random_phase);
  for (int k = 0; k < actors; ++k) EXPECT_TRUE(f.add_actor(static_cast<std::size_t>(k), std::string("actor").append(std::to_string(k))).ok());
  return f;
}

// Updates `fleet` to `world`, failing the test on error.
inline FleetChanges update(Fleet& fleet, const WorldSnapshot& world) {
  auto changes = fleet.update(world);
  EXPECT_TRUE(changes.ok()) << (changes.ok() ? "" : changes.error().message);
  return changes.ok() ? *changes : FleetChanges{};
}

}  // namespace autocast::sim::testing
