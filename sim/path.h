// Actor paths: a polyline in the map plane with arc length, built from a sequence of SUMO lanes
// (junction lanes found from the network's links), optionally shifted sideways (overtaking).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/core/geometry.h"
#include "sim/core/road_network.h"
#include "sim/core/status.h"

namespace autocast::sim {

class Path {
 public:
  Path() = default;
  explicit Path(std::vector<Eigen::Vector2d> points);  // consecutive duplicates removed

  double length_m() const { return s_.empty() ? 0.0 : s_.back(); }
  const std::vector<Eigen::Vector2d>& points() const { return p_; }
  Eigen::Vector2d point_at(double s_m) const;  // clamped to [0, length]
  double heading_at(double s_m) const;          // of the segment under s
  Pose2 pose_at(double s_m) const { const auto p = point_at(s_m); return {p.x(), p.y(), heading_at(s_m)}; }
  // Arc length of the point of the path nearest to q.
  double project(const Eigen::Vector2d& q) const;
  // First crossing with another path: arc lengths on this path and on `other`, or false.
  bool first_crossing(const Path& other, double& s_this, double& s_other) const;

 private:
  std::size_t segment_at(double s_m) const;
  std::vector<Eigen::Vector2d> p_;
  std::vector<double> s_;  // cumulative arc length at each point
};

// Concatenates the lanes' centre lines, inserting the junction lanes that connect consecutive lanes.
// Two lanes of one edge in a row (a lane change, sim::route_lanes) give the second lane's line there.
Expected<Path> lane_chain_path(const RoadNetwork& net, const std::vector<std::string>& lanes);

// Lateral shift profile for passing an obstacle on the left: 0 before s_start, a smooth (cosine)
// ramp to `offset_m` over ramp_m, flat, and a ramp back ending at s_end.
struct PassManoeuvre {
  double s_start_m = 0.0;  // ramp out begins
  double s_end_m = 0.0;    // ramp back ends
  double ramp_m = 12.0;
  double offset_m = 3.5;   // to the left of the lane centre line
  double offset_at(double s_m) const;
};

// Resamples `base` at step_m with the manoeuvre's sideways offset applied (left normal).
Path shifted_path(const Path& base, const PassManoeuvre& m, double step_m = 0.5);

}  // namespace autocast::sim
