// Low-level control (§4.3.2, third timescale): pure-pursuit steering on the planned trajectory and
// speed control on its speed profile (feed-forward acceleration + proportional feedback), within
// steering, steering-rate, acceleration and braking limits, integrated as a kinematic bicycle each
// traffic step. The run loop applies the resulting pose and speed to the SUMO actor (moveToXY), so
// the actor's motion is exactly what this integrates.
#pragma once

#include "sim/core/geometry.h"
#include "sim/core/trajectory.h"

namespace autocast::planner {

struct ControllerParams {
  double wheelbase_m = 2.7;              // passenger car; axles assumed symmetric about the body centre
  double max_steer_rad = 0.6;            // ~34 degrees at the front wheels
  double max_steer_rate_radps = 1.0;
  double max_accel_mps2 = 3.0;           // above the planner's 2 m/s^2 so feedback has headroom
  double max_brake_mps2 = 6.0;           // physical braking limit
  double max_lateral_accel_mps2 = 5.0;   // tyre limit: curvature capped at a_lat / v^2
  double lookahead_min_m = 3.0;          // pure pursuit look-ahead = max(min, time * speed)
  double lookahead_time_s = 0.8;
  double speed_gain_per_s = 2.0;         // proportional speed feedback
  bool operator==(const ControllerParams&) const = default;
};

struct ControllerState {
  Pose2 pose;              // centre of the body
  double speed_mps = 0.0;
  double steer_rad = 0.0;
  double accel_mps2 = 0.0; // applied during the last step
  bool operator==(const ControllerState&) const = default;
};

// What the run loop applies to the SUMO actor for this traffic step.
struct ControlCommand {
  Pose2 pose;
  double speed_mps = 0.0;
  bool operator==(const ControlCommand&) const = default;
};

// Reference speed and feed-forward acceleration on a trajectory at arc length s (v^2 linear between waypoints).
struct SpeedReference {
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
};

class Controller {
 public:
  explicit Controller(const ControllerParams& params = {}) : params_(params) {}
  // Advances the state by dt_s following the trajectory (an empty or held trajectory brings the vehicle to rest).
  ControllerState step(const ControllerState& state, const Trajectory& trajectory, double dt_s) const;
  const ControllerParams& params() const { return params_; }

 private:
  ControllerParams params_;
};

// Arc length of the closest point of the trajectory's polyline to p, and the lateral distance to it.
struct TrajectoryProjection {
  double s_m = 0.0;
  double lateral_m = 0.0;
};
TrajectoryProjection project_on(const Trajectory& t, const Eigen::Vector2d& p);
SpeedReference speed_reference(const Trajectory& t, double s_m);

}  // namespace autocast::planner
