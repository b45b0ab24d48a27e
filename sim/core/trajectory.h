// A planned trajectory: timed waypoints, the first being the vehicle's current pose. Made by the
// planner, broadcast in the control plane, read by relevance (perception) and the RSU.
#pragma once

#include <vector>

#include "sim/core/geometry.h"
#include "sim/core/time.h"

namespace autocast {

struct Waypoint {
  Pose2 pose;
  Time time;          // absolute simulation time at which the vehicle expects to be here
  double speed_mps = 0.0;
  bool operator==(const Waypoint&) const = default;
};

struct Trajectory {
  std::vector<Waypoint> waypoints;  // non-decreasing times

  bool empty() const { return waypoints.empty(); }
  // Position at time t by linear interpolation; clamps to the ends.
  Pose2 at(Time t) const;
  bool operator==(const Trajectory&) const = default;
};

}  // namespace autocast
