#include "sim/faults.h"

#include "sim/core/geometry.h"
#include "sim/core/rng.h"

namespace autocast::sim {

bool FaultInjection::lidar_dead(VehicleId vehicle, bool is_ego) const {
  return config_.lidar_failure > 0 && !is_ego &&
         RngStream(seed_, "fault.lidar", static_cast<std::uint64_t>(vehicle.value)).bernoulli(config_.lidar_failure);
}

Eigen::Isometry3d FaultInjection::shared_pose(const Eigen::Isometry3d& sensor_pose, VehicleId sender, std::uint64_t interval) const {
  const auto& f = config_;
  if (f.pose_sigma_m <= 0 && f.yaw_sigma_deg <= 0) return sensor_pose;
  RngStream rng(seed_, "fault.pose", static_cast<std::uint64_t>(sender.value) * 1'000'003ULL + interval);
  const double dx = rng.normal(0, f.pose_sigma_m), dy = rng.normal(0, f.pose_sigma_m);
  const double dyaw = rng.normal(0, f.yaw_sigma_deg) * kPi / 180.0;
  return Eigen::Translation3d(dx, dy, 0) * sensor_pose * Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ());
}

}  // namespace autocast::sim
