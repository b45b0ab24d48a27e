// The narrow geometry interface the radio needs: is the straight line between two antennas clear,
// blocked by a vehicle (of what height), or blocked by a building? Perception implements it on its
// Embree scene; radio_models tests it with a fake. Declared here so radio never includes perception.
#pragma once

#include <Eigen/Core>

namespace autocast {

enum class LinkObstruction { kClear, kVehicle, kBuilding };

struct LineOfSight {
  LinkObstruction obstruction = LinkObstruction::kClear;
  double blocker_height_m = 0.0;  // tallest blocking vehicle, when obstruction == kVehicle
  int vehicle_blockers = 0;       // number of distinct vehicles crossed
  bool operator==(const LineOfSight&) const = default;
};

class LineOfSightQuery {
 public:
  virtual ~LineOfSightQuery() = default;
  // a and b are antenna positions in the map frame (metres, z up). Must be thread-safe for concurrent
  // const calls on one committed scene.
  virtual LineOfSight query(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const = 0;
};

}  // namespace autocast
