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

// Where the route moves from one lane of an edge to another of the same edge (a SUMO route that
// needs a lane change: an on-ramp's lane that ends, an exit lane, a turn lane before a junction).
struct LaneChange {
  double start_s_m = 0.0;  // the reference leaves the old lane's centre here...
  double end_s_m = 0.0;    // ...and is on the new lane's centre from here
  double offset_m = 0.0;   // signed lateral distance, + = to the left
  double edge_end_s_m = 0.0;  // where the edge (and the old lane) ends
  std::vector<Eigen::Vector2d> old_lane;  // the old lane's centre line from start_s_m to its end
  double old_width_m = 3.2;
  bool operator==(const LaneChange&) const = default;
};

class ReferencePath {
 public:
  ReferencePath() = default;
  // points: at least two distinct points; widths_m: one per segment (points.size() - 1) or one for all.
  ReferencePath(std::vector<Eigen::Vector2d> points, std::vector<double> widths_m);

  // Concatenates the lanes' centre lines. When lane i does not end where lane i+1 starts, the internal
  // (junction) lane of the network that joins them is inserted; failing that, a straight connector.
  // Two lanes of the same edge in a row are a lane change on that edge: the reference blends from
  // the first lane's centre to the second's (smoothstep) over lane_change_m from the edge's start
  // (at most the edge's length), so the planner's search moves over there as it pulls out to
  // overtake, toward the reference; more than two lanes of one edge in a row is an error.
  static Expected<ReferencePath> from_lanes(const RoadNetwork& net, const std::vector<std::string>& lane_ids,
                                            double lane_change_m = 60.0);

  bool empty() const { return points_.size() < 2; }
  double length_m() const { return s_.empty() ? 0.0 : s_.back(); }
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  const std::vector<double>& s() const { return s_; }         // arc length at each point
  const std::vector<double>& widths_m() const { return widths_; }  // per segment
  const std::vector<LaneChange>& lane_changes() const { return changes_; }  // in driving order
  // The lane changes that overlap [s0_m, s1_m] (a plan's stretch of the route).
  bool changes_lane_within(double s0_m, double s1_m) const;
  // The route up to change k's start, then on along the old lane to its end (where the ego drives
  // while it gives way to the target lane's traffic).
  ReferencePath keeping_lane(std::size_t k) const;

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
  std::vector<LaneChange> changes_;
};

}  // namespace autocast::planner
