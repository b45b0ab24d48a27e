// The route an agent follows, as one polyline in driving direction with lane widths: built from a
// sequence of SUMO lane ids (junction connector lanes inserted automatically) or from a goal
// polyline. The planner measures progress (s) and lateral offset (d) against it.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/core/road_network.h"
#include "sim/core/status.h"

namespace autocast::planner {

struct PathProjection {
  double s_m = 0.0;          // arc length of the closest point
  double d_m = 0.0;          // signed lateral offset, + to the left of the driving direction
  double heading_rad = 0.0;  // direction of the path at the closest point
  std::size_t segment = 0;
  bool operator==(const PathProjection&) const = default;
};

class ReferencePath {
 public:
  ReferencePath() = default;
  // points: at least two distinct points; widths_m: one per segment (points.size() - 1) or one for all.
  ReferencePath(std::vector<Eigen::Vector2d> points, std::vector<double> widths_m);

  // Concatenates the lanes' centre lines. When lane i does not end where lane i+1 starts, the internal
  // (junction) lane of the network that joins them is inserted; failing that, a straight connector.
  static Expected<ReferencePath> from_lanes(const RoadNetwork& net, const std::vector<std::string>& lane_ids);

  bool empty() const { return points_.size() < 2; }
  double length_m() const { return s_.empty() ? 0.0 : s_.back(); }
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  const std::vector<double>& s() const { return s_; }         // arc length at each point
  const std::vector<double>& widths_m() const { return widths_; }  // per segment

  Eigen::Vector2d point_at(double s_m) const;   // clamps to the ends
  double heading_at(double s_m) const;
  double width_at(double s_m) const;
  PathProjection project(const Eigen::Vector2d& p) const;  // closest point over all segments
  // Closest point among segments overlapping [s_min_m, s_max_m] (keeps progress continuous on routes
  // that pass near themselves, e.g. a left turn).
  PathProjection project(const Eigen::Vector2d& p, double s_min_m, double s_max_m) const;

  bool operator==(const ReferencePath&) const = default;

 private:
  std::size_t segment_at(double s_m) const;
  std::vector<Eigen::Vector2d> points_;
  std::vector<double> s_;
  std::vector<double> widths_;
};

}  // namespace autocast::planner
