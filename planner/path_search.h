// A* path search on the drivable grid (§4.3.2 "Path Planning"), as a lattice over (position, heading):
// every expansion drives a circular arc of fixed length whose curvature is at most what the current
// speed allows (lateral-acceleration limit), so the path is smooth by construction. Cost per metre
// prefers the reference lane; the oncoming lane costs extra and is used only when the own lane is
// blocked (overtaking). Blocked and undrivable cells are never entered.
#pragma once

#include <vector>

#include "planner/grid.h"
#include "planner/reference_path.h"
#include "sim/core/geometry.h"

namespace autocast::planner {

struct SearchParams {
  double step_m = 1.5;                       // arc length of one motion primitive (3 cells at 0.5 m)...
  double max_step_m = 6.0;                   // ...longer at speed, so the widest turn changes heading by >= 1 bin
  double sample_m = 0.25;                    // collision-check spacing along a primitive
  int curvature_levels = 2;                  // primitives per side: kappa_max * k / levels, k = 1..levels
  double max_lateral_accel_mps2 = 3.0;       // kappa_max(v) = a_lat / v^2 (comfortable lateral acceleration)
  double max_curvature_1pm = 0.2;            // vehicle steering limit (5 m turning radius)
  double min_speed_for_curvature_mps = 3.0;  // below this speed the lateral limit uses this speed
  double closed_cell_m = 1.0;                // resolution of the visited-state set
  int heading_bins = 72;                     // 5 degree heading bins in the visited-state set
  double lane_heading_tolerance_rad = 0.9;   // ~50 degrees: how far from a lane direction counts as "along"
  bool allow_oncoming = true;                // false: never against a lane's direction (a car that keeps its lane)
  double oncoming_cost_per_m = 3.0;          // extra cost per metre driven against a lane's direction
  double off_reference_cost_per_m = 1.0;     // extra cost per metre outside the reference lane
  // Extra cost per metre inside an object's clearance margin: a path keeps the margin wherever there is
  // room (at 4 a pull-out hugged a truck's corner, and a 0.1 m change of the truck's box closed it).
  double margin_cost_per_m = 20.0;
  double lateral_cost_per_m2 = 1.0;          // cost per metre per metre of offset: return to the lane centre early
  double curvature_change_cost = 0.5;        // per change of primitive curvature, per 1/kappa_max
  double heuristic_weight = 1.1;             // weighted A*: at most 1.1x the optimal cost (more lets a lane offset persist)
  int max_expansions = 8000;                 // then the best partial path is returned
  double goal_lateral_tolerance_m = 0.3;     // goal: s >= goal_s, |d| below this, heading near the lane
  double goal_heading_tolerance_rad = 0.12;  // ~7 degrees: a looser end heading overshoots the lane at speed
  double start_clearance_m = 1.0;            // the first metre may cross blocked cells (ego already there)
  double body_offset_m = 1.35;               // blocked cells are checked at the centre and this far ahead/behind
                                             // (body_discs: a third of the length)
  bool operator==(const SearchParams&) const = default;
};

struct PathPoint {
  Pose2 pose;                 // centre of the vehicle, heading along the path
  double s_m = 0.0;           // arc length from the start
  double curvature_1pm = 0.0;
  bool oncoming = false;      // in a lane against its direction of travel
  bool operator==(const PathPoint&) const = default;
};

struct PathResult {
  bool found = false;            // reached the goal; otherwise points is the best partial path
  std::vector<PathPoint> points;  // from the start pose, spaced at SearchParams::sample_m
  double cost = 0.0;
  int expansions = 0;
  double max_curvature_1pm = 0.0;  // the limit used for this search
  bool uses_oncoming = false;
  bool operator==(const PathResult&) const = default;
};

// The rest of `previous` (a path found on an earlier tick) from the point nearest `start`, when the
// vehicle is still on it (within lateral_m and heading_rad) and every sample is drivable along a lane
// and free of blocked cells under the same body rule as the search (centre and +-body_offset_m);
// found = true then. Empty otherwise. A lattice search started from a pose slightly off its own
// earlier path can miss a tight pull-out it found a tick before; keeping the earlier path is what
// the vehicle is already doing.
PathResult continue_path(const DrivableGrid& grid, const PathResult& previous, const Pose2& start, const SearchParams& p,
                         double lateral_m = 0.5, double heading_rad = 0.15);

// Curvature limit at speed v: min(max_curvature, a_lat / max(v, v_min)^2).
double max_curvature(double speed_mps, const SearchParams& p);

// Searches from start toward reference progress goal_s_m.
PathResult search_path(const DrivableGrid& grid, const RouteField& field, const ReferencePath& ref, const Pose2& start,
                       double speed_mps, double goal_s_m, const SearchParams& params);

}  // namespace autocast::planner
