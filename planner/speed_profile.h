// Speed profile and trajectory (§4.3.2 "Trajectory Planning"): equally spaced waypoints on the path,
// speeds limited by the target speed, the lateral-acceleration limit on curves, the acceleration
// limit, and an optional stop point (planned stop decel); times from constant acceleration between
// waypoints, dt = 2 ds / (v_i + v_{i+1}). First waypoint = the current pose at the current time.
#pragma once

#include <optional>
#include <vector>

#include "planner/path_search.h"
#include "sim/core/time.h"
#include "sim/core/trajectory.h"

namespace autocast::planner {

struct SpeedParams {
  double target_speed_mps = 11.11;         // 40 km/h
  double accel_mps2 = 2.0;                 // AutoCast's A* agent assumes 2 m/s^2 to target speed
  double stop_decel_mps2 = 4.0;            // planned stops (conflicts, end of path); leaves headroom to the brake limit
  double brake_mps2 = 6.0;                 // physical braking limit: the profile never asks for more
  // v <= sqrt(a_lat / |kappa|) on curves. Below the search's 3 m/s^2 on purpose: at the speed the
  // profile allows on a planned arc, the next search (at that speed) still allows that arc.
  double max_lateral_accel_mps2 = 2.0;
  double waypoint_spacing_m = 1.0;
  double hold_horizon_s = 5.0;             // a stopped trajectory ends with the final pose held this long
  bool operator==(const SpeedParams&) const = default;
};

// Waypoint poses at equal spacing along the path (the last may be closer), with curvature.
struct Resampled {
  std::vector<Pose2> poses;
  std::vector<double> s_m;
  std::vector<double> curvature_1pm;
};
Resampled resample_path(const std::vector<PathPoint>& path, double spacing_m);
// Adds a waypoint exactly at s_m (e.g. a planned stop) unless one is already within 1 mm.
void insert_waypoint_at(Resampled& path, double s_m);

// Speeds at each s: forward pass from v0 with accel (never braking harder than brake_mps2), backward
// pass from the caps with stop_decel. stop_s_m: speed 0 from there on. end_speed_mps: cap at the last point.
std::vector<double> speed_profile(const std::vector<double>& s_m, const std::vector<double>& curvature_1pm, double v0_mps,
                                  std::optional<double> stop_s_m, std::optional<double> end_speed_mps,
                                  const SpeedParams& p);

// Waypoints with times; cut at the first standstill after the start, then held for hold_horizon_s.
Trajectory make_trajectory(const Resampled& path, const std::vector<double>& speeds_mps, Time now, const SpeedParams& p);

// Arc length along the trajectory's polyline at each waypoint.
std::vector<double> trajectory_s(const Trajectory& t);

}  // namespace autocast::planner
