// The World snapshot: what every stage knows of the traffic at one instant. Made by the SUMO bridge
// (sim), read by perception, radio and results. Plain values only.
#pragma once

#include <string>
#include <vector>

#include "sim/core/geometry.h"
#include "sim/core/ids.h"
#include "sim/core/time.h"

namespace autocast {

enum class Role { kEgo, kCollider, kOccluder, kBackground };
const char* role_name(Role r);

// Coarse body class: decides the LiDAR prototype mesh and the blocker height in the channel.
enum class VehicleClass { kCar, kTruck, kBus, kBicycle, kPedestrian };
const char* vehicle_class_name(VehicleClass c);
VehicleClass vehicle_class_from_sumo(const std::string& sumo_vclass);

struct VehicleState {
  VehicleId id;                // index within the run, stable while the vehicle exists
  std::string name;            // SUMO id
  Role role = Role::kBackground;
  std::string vtype;           // SUMO vType id
  VehicleClass vclass = VehicleClass::kCar;
  std::string sumo_vclass;     // SUMO's vClass of its vType ("passenger", "truck", ...)
  double length_m = 4.5;       // SUMO default passenger length
  double width_m = 1.8;
  double height_m = 1.5;
  Pose2 pose;                  // centre of the body (SUMO reports the front bumper; the bridge shifts it)
  double z_m = 0.0;            // ground elevation under the vehicle
  double speed_mps = 0.0;
  std::string lane;            // SUMO lane id, "" when off-network

  OrientedBox2 box() const { return {pose.position(), length_m, width_m, pose.heading_rad}; }
  bool operator==(const VehicleState&) const = default;
};

struct WorldSnapshot {
  Time time;
  std::vector<VehicleState> vehicles;  // ordered by id

  const VehicleState* find(VehicleId id) const;
  const VehicleState* find(const std::string& name) const;
  bool operator==(const WorldSnapshot&) const = default;
};

}  // namespace autocast
