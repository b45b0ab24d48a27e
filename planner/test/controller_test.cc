#include "planner/controller.h"

#include <gtest/gtest.h>

#include <cmath>

#include "planner/speed_profile.h"

namespace autocast::planner {
namespace {

// A path sampled every 0.25 m: straight for lead_m, then an arc of curvature k for arc_m.
std::vector<PathPoint> lead_then_arc(double lead_m, double k, double arc_m) {
  std::vector<PathPoint> p;
  for (double s = 0; s <= lead_m + arc_m + 1e-9; s += 0.25) {
    Pose2 q{s, 0, 0};
    if (s > lead_m) {
      const double a = s - lead_m, h = k * a;
      q = Pose2{lead_m + std::sin(h) / k, (1 - std::cos(h)) / k, h};
    }
    p.push_back(PathPoint{q, s, s > lead_m ? k : 0.0, false});
  }
  return p;
}

struct TrackCase {
  const char* name;
  double curvature;    // 0 = straight
  double start_offset; // initial lateral offset (m)
  double max_settled_error_m;
};

class Tracking : public ::testing::TestWithParam<TrackCase> {};

// Follows a fixed trajectory at 10 m/s for 12 s with 20 ms steps; after the first 4 s the lateral
// distance to the path stays within the stated tolerance and the speed within 0.1 m/s of the profile.
TEST_P(Tracking, LateralErrorWithinTolerance) {
  const auto c = GetParam();
  SpeedParams sp;
  sp.target_speed_mps = 10.0;
  const double k = c.curvature;
  const auto path = k == 0 ? lead_then_arc(200, 1.0, 0) : lead_then_arc(20, k, 180);
  const Resampled r = resample_path(path, 1.0);
  const auto v = speed_profile(r.s_m, r.curvature_1pm, 10.0, std::nullopt, std::nullopt, sp);
  const Trajectory traj = make_trajectory(r, v, Time{}, sp);
  const Controller ctl;
  ControllerState st;
  st.pose = Pose2{0, c.start_offset, 0};
  st.speed_mps = 10.0;
  double worst = 0, worst_speed = 0;
  for (int i = 1; i <= 600; ++i) {
    st = ctl.step(st, traj, 0.02);
    if (i * 0.02 >= 4.0) {
      const auto pr = project_on(traj, st.pose.position());
      worst = std::max(worst, pr.lateral_m);
      worst_speed = std::max(worst_speed, std::abs(st.speed_mps - speed_reference(traj, pr.s_m).speed_mps));
    }
    EXPECT_LE(std::abs(st.steer_rad), ctl.params().max_steer_rad + 1e-12);
  }
  EXPECT_LE(worst, c.max_settled_error_m) << c.name;
  EXPECT_LE(worst_speed, 0.1) << c.name;
  EXPECT_GT(project_on(traj, st.pose.position()).s_m, 100.0);  // it actually drove along
}

INSTANTIATE_TEST_SUITE_P(Paths, Tracking,
                         ::testing::Values(TrackCase{"straight", 0.0, 0.5, 0.05},
                                           TrackCase{"curve_r50", 1.0 / 50, 0.0, 0.3},
                                           TrackCase{"curve_r40_offset", 1.0 / 40, -0.4, 0.35}),
                         [](const auto& i) { return std::string(i.param.name); });

TEST(Controller, StopsAtEndOfStoppingTrajectory) {
  SpeedParams sp;
  sp.target_speed_mps = 10.0;
  const Resampled r = resample_path(lead_then_arc(60, 1.0, 0), 1.0);
  const auto v = speed_profile(r.s_m, r.curvature_1pm, 10.0, 40.0, std::nullopt, sp);
  const Trajectory traj = make_trajectory(r, v, Time{}, sp);
  const Controller ctl;
  ControllerState st;
  st.speed_mps = 10.0;
  for (int i = 0; i < 500; ++i) {
    st = ctl.step(st, traj, 0.02);
    EXPECT_LE(st.accel_mps2, ctl.params().max_accel_mps2 + 1e-9);
    EXPECT_GE(st.accel_mps2, -ctl.params().max_brake_mps2 - 1e-9);
  }
  EXPECT_EQ(st.speed_mps, 0.0);
  EXPECT_NEAR(st.pose.x_m, 40.0, 0.3);  // stop precision of the speed loop
}

}  // namespace
}  // namespace autocast::planner
