#include "sim/core/world.h"

#include <algorithm>

namespace autocast {

const char* role_name(Role r) {
  switch (r) {
    case Role::kEgo: return "ego";
    case Role::kCollider: return "collider";
    case Role::kOccluder: return "occluder";
    case Role::kBackground: return "background";
  }
  return "?";
}

const char* vehicle_class_name(VehicleClass c) {
  switch (c) {
    case VehicleClass::kCar: return "car";
    case VehicleClass::kTruck: return "truck";
    case VehicleClass::kBus: return "bus";
    case VehicleClass::kBicycle: return "bicycle";
    case VehicleClass::kPedestrian: return "pedestrian";
  }
  return "?";
}

VehicleClass vehicle_class_from_sumo(const std::string& c) {
  if (c == "truck" || c == "trailer" || c == "delivery") return VehicleClass::kTruck;
  if (c == "bus" || c == "coach" || c == "tram") return VehicleClass::kBus;
  if (c == "bicycle" || c == "moped" || c == "motorcycle") return VehicleClass::kBicycle;
  if (c == "pedestrian") return VehicleClass::kPedestrian;
  return VehicleClass::kCar;
}

const VehicleState* WorldSnapshot::find(VehicleId id) const {
  auto it = std::lower_bound(vehicles.begin(), vehicles.end(), id,
                             [](const VehicleState& v, VehicleId x) { return v.id < x; });
  return it != vehicles.end() && it->id == id ? &*it : nullptr;
}

const VehicleState* WorldSnapshot::find(const std::string& name) const {
  for (const auto& v : vehicles)
    if (v.name == name) return &v;
  return nullptr;
}

}  // namespace autocast
