#include "sim/core/trajectory.h"

#include <algorithm>

#include "sim/core/check.h"

namespace autocast {

Pose2 Trajectory::at(Time t) const {
  AC_CHECK(!waypoints.empty());
  if (t <= waypoints.front().time) return waypoints.front().pose;
  if (t >= waypoints.back().time) return waypoints.back().pose;
  auto it = std::upper_bound(waypoints.begin(), waypoints.end(), t,
                             [](Time x, const Waypoint& w) { return x < w.time; });
  const Waypoint& b = *it;
  const Waypoint& a = *(it - 1);
  const double span = static_cast<double>((b.time - a.time).ns);
  const double u = span > 0 ? static_cast<double>((t - a.time).ns) / span : 0.0;
  return Pose2{a.pose.x_m + u * (b.pose.x_m - a.pose.x_m), a.pose.y_m + u * (b.pose.y_m - a.pose.y_m),
               a.pose.heading_rad + u * wrap_angle(b.pose.heading_rad - a.pose.heading_rad)};
}

}  // namespace autocast
