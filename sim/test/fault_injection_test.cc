// The fault-injection stage (sim/faults.h) on its own: what each fault does to a chance, a pose and a
// sensor, and that every draw is a function of (seed, who, when) only. No SUMO, no scene.
#include "sim/faults.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/core/geometry.h"

namespace autocast::sim {
namespace {

scenarios::FaultConfig none() { return {}; }

TEST(FaultInjection, WithoutFaultsNothingChanges) {
  const FaultInjection f(none(), 7);
  EXPECT_EQ(f.control_chance(0.8), 0.8);
  EXPECT_EQ(f.schedule_chance(0.3), 0.3);
  EXPECT_FALSE(f.rsu_down(Time::from_seconds(1)));
  for (int id = 0; id < 50; ++id) EXPECT_FALSE(f.lidar_dead(VehicleId{id}, false));
  const Eigen::Isometry3d pose = make_pose3(10, -4, 1.8, 0.3);
  EXPECT_TRUE(f.shared_pose(pose, VehicleId{3}, 12).isApprox(pose, 0.0));
}

TEST(FaultInjection, LossesScaleTheLinksChance) {
  scenarios::FaultConfig c;
  c.control_loss = 0.25;
  c.schedule_loss = 0.5;
  const FaultInjection f(c, 7);
  EXPECT_DOUBLE_EQ(f.control_chance(0.8), 0.6);
  EXPECT_DOUBLE_EQ(f.schedule_chance(0.8), 0.4);
}

TEST(FaultInjection, RsuOutageIsHalfOpen) {
  scenarios::FaultConfig c;
  c.rsu_down_from = Time::from_seconds(2);
  c.rsu_down_to = Time::from_seconds(3);
  const FaultInjection f(c, 7);
  EXPECT_FALSE(f.rsu_down(Time::from_ms(1999)));
  EXPECT_TRUE(f.rsu_down(Time::from_seconds(2)));
  EXPECT_TRUE(f.rsu_down(Time::from_ms(2999)));
  EXPECT_FALSE(f.rsu_down(Time::from_seconds(3)));
}

// About lidar_failure of the vehicles lose their LiDAR (2000 draws: 3 sigma of a share 0.3 is 0.031),
// never the ego, and the same vehicle the same way every time (a draw per vehicle id, not per call).
TEST(FaultInjection, LidarFailureIsAShareOfVehiclesNeverTheEgo) {
  scenarios::FaultConfig c;
  c.lidar_failure = 0.3;
  const FaultInjection f(c, 11);
  int dead = 0;
  for (int id = 0; id < 2000; ++id) {
    const bool d = f.lidar_dead(VehicleId{id}, false);
    dead += d;
    EXPECT_EQ(d, f.lidar_dead(VehicleId{id}, false));
    EXPECT_FALSE(f.lidar_dead(VehicleId{id}, true));
  }
  EXPECT_NEAR(dead / 2000.0, 0.3, 0.031);
  // Another seed, another set of vehicles.
  const FaultInjection g(c, 12);
  int differ = 0;
  for (int id = 0; id < 200; ++id) differ += f.lidar_dead(VehicleId{id}, false) != g.lidar_dead(VehicleId{id}, false);
  EXPECT_GT(differ, 0);
}

// The self-localisation error: per (sender, interval), the same for every receiver (a pure function),
// with the configured spread (2000 intervals: the sample sigma within 5%).
TEST(FaultInjection, SharedPoseErrorHasItsSigmaAndRepeats) {
  scenarios::FaultConfig c;
  c.pose_sigma_m = 0.5;
  c.yaw_sigma_deg = 2.0;
  const FaultInjection f(c, 3);
  const Eigen::Isometry3d pose = make_pose3(100, 50, 1.8, 0.0);
  double sx = 0, sxx = 0, syaw = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const Eigen::Isometry3d p = f.shared_pose(pose, VehicleId{4}, static_cast<std::uint64_t>(k));
    EXPECT_TRUE(p.isApprox(f.shared_pose(pose, VehicleId{4}, static_cast<std::uint64_t>(k)), 0.0));
    EXPECT_NEAR(p.translation().z(), 1.8, 1e-12);  // only x, y and yaw are off
    const double dx = p.translation().x() - 100;
    sx += dx;
    sxx += dx * dx;
    const double yaw = std::atan2(p.linear()(1, 0), p.linear()(0, 0)) * 180.0 / kPi;
    syaw += yaw * yaw;
  }
  EXPECT_NEAR(sx / n, 0.0, 0.05);
  EXPECT_NEAR(std::sqrt(sxx / n), 0.5, 0.025);
  EXPECT_NEAR(std::sqrt(syaw / n), 2.0, 0.1);
  EXPECT_FALSE(f.shared_pose(pose, VehicleId{4}, 1).isApprox(f.shared_pose(pose, VehicleId{5}, 1)));
}

}  // namespace
}  // namespace autocast::sim
