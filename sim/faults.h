// Fault injection (fault.*, the fault study): what degrades the AutoCast planes, drawn from the run's
// seed so a faulty run replays exactly. The stage holds its configuration and nothing else: every draw
// is a named stream of (run seed, what, who), so no draw depends on another or on the order of calls.
//   control_loss    each control message (trajectory, object map) is lost with this extra chance;
//   schedule_loss   each schedule broadcast, likewise;
//   rsu_down_s      in [from, to) the RSUs hear nothing and schedule nothing;
//   lidar_failure   the chance per vehicle (never the ego) that its LiDAR gives nothing all run;
//   pose_sigma_m,   a sender shares its objects with its sensor pose off by this self-localisation
//   yaw_sigma_deg   error, drawn per sender and interval (the same for every receiver).
#pragma once

#include <cstdint>

#include <Eigen/Geometry>

#include "scenarios/run_config.h"
#include "sim/core/ids.h"
#include "sim/core/time.h"

namespace autocast::sim {

class FaultInjection {
 public:
  FaultInjection(const scenarios::FaultConfig& config, std::uint64_t seed) : config_(config), seed_(seed) {}

  // The chance a control message / a schedule broadcast gets through, given the link's own chance.
  double control_chance(double link) const { return link * (1.0 - config_.control_loss); }
  double schedule_chance(double link) const { return link * (1.0 - config_.schedule_loss); }
  // The RSUs are out (they hear and schedule nothing) at t.
  bool rsu_down(Time t) const { return config_.rsu_down(t); }
  // Whether `vehicle`'s LiDAR is dead all run (one draw per vehicle id; the ego's never is).
  bool lidar_dead(VehicleId vehicle, bool is_ego) const;
  // The pose `sender` shares its objects with at decision interval `interval`: `sensor_pose` off by
  // the self-localisation error (unchanged without one).
  Eigen::Isometry3d shared_pose(const Eigen::Isometry3d& sensor_pose, VehicleId sender, std::uint64_t interval) const;

 private:
  scenarios::FaultConfig config_;
  std::uint64_t seed_ = 1;
};

}  // namespace autocast::sim
