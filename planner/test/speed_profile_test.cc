#include "planner/speed_profile.h"

#include <gtest/gtest.h>

#include <cmath>

namespace autocast::planner {
namespace {

std::vector<PathPoint> straight(double length_m, double step_m = 0.25) {
  std::vector<PathPoint> p;
  for (double s = 0; s <= length_m + 1e-9; s += step_m) p.push_back(PathPoint{Pose2{s, 0, 0}, s, 0.0, false});
  return p;
}

// Times on a straight path from rest: t(s) = sqrt(2 s / a) while accelerating, then cruising at v.
// The profile is exact for constant acceleration between waypoints; the tolerance covers the one
// waypoint interval in which acceleration ends (none here: 25 m is a waypoint) and rounding to ns.
TEST(SpeedProfile, TimesAgreeWithAnalyticKinematics) {
  SpeedParams p;
  p.target_speed_mps = 10.0;
  p.accel_mps2 = 2.0;
  const Resampled r = resample_path(straight(100), p.waypoint_spacing_m);
  ASSERT_EQ(r.poses.size(), 101u);
  const auto v = speed_profile(r.s_m, r.curvature_1pm, 0.0, std::nullopt, std::nullopt, p);
  const Time t0 = Time::from_seconds(3);
  const Trajectory t = make_trajectory(r, v, t0, p);
  ASSERT_EQ(t.waypoints.size(), 101u);
  EXPECT_EQ(t.waypoints.front().pose, (Pose2{0, 0, 0}));
  EXPECT_EQ(t.waypoints.front().time, t0);
  const double s_acc = 10.0 * 10.0 / (2 * 2.0);  // 25 m
  for (const auto& w : t.waypoints) {
    const double s = w.pose.x_m;
    const double expect = s <= s_acc ? std::sqrt(2 * s / 2.0) : 5.0 + (s - s_acc) / 10.0;
    EXPECT_NEAR((w.time - t0).seconds(), expect, 1e-6) << "s = " << s;
    EXPECT_NEAR(w.speed_mps, std::min(10.0, std::sqrt(2 * 2.0 * s)), 1e-9);
  }
}

TEST(SpeedProfile, StopsAtTheStopPointWithPlannedDeceleration) {
  SpeedParams p;
  p.target_speed_mps = 10.0;
  p.stop_decel_mps2 = 4.0;
  const Resampled r = resample_path(straight(100), 1.0);
  const auto v = speed_profile(r.s_m, r.curvature_1pm, 10.0, 60.0, std::nullopt, p);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double s = r.s_m[i];
    EXPECT_NEAR(v[i], s >= 60 ? 0.0 : std::min(10.0, std::sqrt(2 * 4.0 * (60 - s))), 1e-9) << s;
  }
  const Trajectory t = make_trajectory(r, v, Time{}, p);
  // Cruise 47.5 m at 10 m/s, then brake 12.5 m at 4 m/s^2 (2.5 s); ends at 60 m, held 5 s.
  ASSERT_GE(t.waypoints.size(), 2u);
  const Waypoint& stop = t.waypoints[t.waypoints.size() - 2];
  EXPECT_NEAR(stop.pose.x_m, 60.0, 1e-9);
  EXPECT_NEAR(stop.time.seconds(), 4.75 + 2.5, 0.02);  // the 1 m spacing straddles the braking onset at 47.5 m
  EXPECT_EQ(t.waypoints.back().pose, stop.pose);
  EXPECT_NEAR((t.waypoints.back().time - stop.time).seconds(), p.hold_horizon_s, 1e-9);
}

TEST(SpeedProfile, TooCloseToStopBrakesAtTheLimitAndOvershoots) {
  SpeedParams p;  // brake limit 6 m/s^2: from 10 m/s the vehicle needs 8.33 m
  const Resampled r = resample_path(straight(30), 1.0);
  const auto v = speed_profile(r.s_m, r.curvature_1pm, 10.0, 5.0, std::nullopt, p);
  for (std::size_t i = 1; i < v.size(); ++i) {
    const double decel = (v[i - 1] * v[i - 1] - v[i] * v[i]) / (2 * (r.s_m[i] - r.s_m[i - 1]));
    EXPECT_LE(decel, p.brake_mps2 + 1e-9);
  }
  EXPECT_GT(v[8], 0.0);
  EXPECT_EQ(v[9], 0.0);
}

TEST(SpeedProfile, CurvatureCapsSpeed) {
  SpeedParams p;
  p.target_speed_mps = 15;
  std::vector<double> s{0, 1, 2, 3}, k{0, 0.02, 0.02, 0};
  const auto v = speed_profile(s, k, 10.0, std::nullopt, std::nullopt, p);
  EXPECT_NEAR(v[1], 10.0, 1e-9);  // sqrt(2 / 0.02) = 10
  EXPECT_NEAR(v[2], 10.0, 1e-9);
  EXPECT_NEAR(v[3], std::sqrt(100 + 2 * 2.0), 1e-9);  // accelerating again after the curve
}

}  // namespace
}  // namespace autocast::planner
