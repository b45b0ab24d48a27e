// Conflict prediction (§4.3.2 "Trajectory Planning and Collision Avoidance"): other road users are
// predicted at constant velocity (tracks) or along their broadcast trajectories over a horizon. The
// ego's trajectory crosses another's predicted path in a zone of consecutive waypoints where the two
// boxes come within a spatial margin (at any predicted time); the zone is a conflict when, for some
// of those encounters, the pass-time windows overlap too, and the conflict begins at the zone's
// entry. Pass time = min(2 s, 6 m / speed) as in the AutoCast A* agent.
#pragma once

#include <optional>
#include <vector>

#include "perception/types.h"
#include "sim/core/geometry.h"
#include "sim/core/ids.h"
#include "sim/core/time.h"
#include "sim/core/trajectory.h"

namespace autocast::planner {

struct ConflictParams {
  double horizon_s = 8.0;          // prediction horizon (the run: relevance_horizon_s)
  double step_s = 0.1;             // prediction step
  double margin_m = 0.8;           // box-to-box distance that counts as a conflict
  double max_pass_time_s = 2.0;    // pass-time window: min(max_pass_time_s, pass_length_m / speed)
  double pass_length_m = 6.0;
  double time_margin_s = 1.0;      // extra slack added to the window overlap test (the run: planner.time_margin_s)
  double moving_speed_mps = 2.5;   // slower tracks are static obstacles (the grid's job), not predicted (planner.moving_speed_mps)
  bool operator==(const ConflictParams&) const = default;
};

// Another road user's predicted motion: boxes at times now + k * step.
struct PredictedObject {
  std::vector<OrientedBox2> boxes;
  std::vector<Time> times;
  std::vector<double> speeds_mps;
  VehicleId truth_vehicle;   // ground truth of the track (metrics), or the trajectory's sender
  bool shared = false;       // from a received object or trajectory
  TrackId track;             // invalid for trajectories
  bool operator==(const PredictedObject&) const = default;
};

// Constant-velocity prediction from the track's state, extrapolated over its staleness first
// (shared: age; own: now - last_update).
PredictedObject predict_track(const perception::Track& t, Time now, const ConflictParams& p);
// Samples a received trajectory (held at its ends) with a box of the sender's size.
PredictedObject predict_trajectory(const Trajectory& t, VehicleId sender, double length_m, double width_m, Time now,
                                   const ConflictParams& p);

struct Conflict {
  std::size_t waypoint = 0;      // first ego waypoint of the conflicting zone
  double s_m = 0.0;              // onset along the ego trajectory, refined to 1/10 of the waypoint spacing
  Eigen::Vector2d point{0, 0};   // ego centre at the onset
  Time ego_time;                 // when the ego would be there
  Time other_time;               // when the other would be closest in time
  std::size_t object = 0;        // index into the objects given
  VehicleId truth_vehicle;
  bool operator==(const Conflict&) const = default;
};

// First conflict along the ego trajectory (s_m from trajectory_s), ego box length x width.
std::optional<Conflict> first_conflict(const Trajectory& ego, const std::vector<double>& ego_s_m, double ego_length_m,
                                       double ego_width_m, const std::vector<PredictedObject>& objects,
                                       const ConflictParams& p);

}  // namespace autocast::planner
