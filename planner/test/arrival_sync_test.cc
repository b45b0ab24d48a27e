#include "planner/arrival_sync.h"

#include <gtest/gtest.h>

#include <cmath>

namespace autocast::planner {
namespace {

ArrivalSyncInput input(double own_d, double own_v, double ref_d, double ref_v, double delta = 0.0) {
  ArrivalSyncInput in;
  in.own_distance_m = own_d;
  in.own_speed_mps = own_v;
  in.reference_distance_m = ref_d;
  in.reference_speed_mps = ref_v;
  in.delta_s = delta;
  in.base_speed_mps = 8.0;
  in.dt_s = 0.1;
  return in;
}

TEST(ArrivalSync, OnScheduleKeepsItsSpeed) {
  ArrivalSyncState st;
  // Both 10 s from the point (delta 1 s: the runner 11 s).
  EXPECT_NEAR(synced_speed({}, st, input(88.0, 8.0, 80.0, 8.0, 1.0)), 8.0, 1e-12);
  EXPECT_FALSE(st.holding);
}

TEST(ArrivalSync, LateSpeedsUpEarlyBrakesWithinItsLimits) {
  ArrivalSyncParams p;
  ArrivalSyncState st;
  // 1 s late: gain 2 m/s^2 per s -> +0.2 m/s in 0.1 s.
  EXPECT_NEAR(synced_speed(p, st, input(88.0, 8.0, 72.0, 8.0)), 8.2, 1e-9);
  // 0.5 s early: -0.1 m/s.
  EXPECT_NEAR(synced_speed(p, st, input(76.0, 8.0, 80.0, 8.0)), 7.9, 1e-9);
  // Far early (the ego stands 40 m out: 40 s at the 1 m/s floor): braking capped at 6 m/s^2.
  EXPECT_NEAR(synced_speed(p, st, input(80.0, 8.0, 40.0, 0.0)), 7.4, 1e-9);
  // Standing and late: accelerates at 2 m/s^2 at most; never above 1.5 x base.
  EXPECT_NEAR(synced_speed(p, st, input(80.0, 0.0, 40.0, 8.0)), 0.2, 1e-9);
  EXPECT_NEAR(synced_speed(p, st, input(200.0, 11.95, 10.0, 8.0)), 12.0, 1e-9);
}

TEST(ArrivalSync, FromTheHoldDistanceOnBaseSpeedAndNoBraking) {
  ArrivalSyncParams p;
  ArrivalSyncState st;
  // 24 m out and far too early (the ego stands): still base speed, and from then on.
  EXPECT_EQ(synced_speed(p, st, input(24.0, 3.0, 30.0, 0.0)), 8.0);
  EXPECT_TRUE(st.holding);
  EXPECT_EQ(synced_speed(p, st, input(30.0, 8.0, 30.0, 0.0)), 8.0);
  // The ego past the point: nothing to meet.
  ArrivalSyncState fresh;
  EXPECT_EQ(synced_speed(p, fresh, input(80.0, 4.0, -1.0, 8.0)), 8.0);
}

// Closed loop on point kinematics (the runner drives at the commanded speed): ego and runner
// 100 m and 110 m from the point at 8 m/s, delta 1 s.
struct Loop {
  double runner_at_point_s = -1;   // when the runner reached the point
  double ego_at_point_s = -1;
  double min_speed_far = 1e9;      // the runner's lowest speed beyond the hold distance
  double gap_at_hold_s = 1e9;      // on reaching the hold distance: its time to the point less the ego's + delta
};
template <class Ego>
Loop run_loop(Ego ego_speed_at, double delta_s) {
  ArrivalSyncParams p;
  ArrivalSyncState st;
  Loop out;
  double d_e = 100.0, d_r = 100.0 + 8.0 * delta_s, v_r = 8.0;
  for (int k = 0; k < 1200 && (out.runner_at_point_s < 0 || (out.ego_at_point_s < 0 && d_e > 1.0)); ++k) {
    const double t = 0.1 * k;
    const double v_e = ego_speed_at(t, d_e);
    ArrivalSyncInput in = input(d_r, v_r, d_e, v_e, delta_s);
    const bool was_holding = st.holding;
    v_r = synced_speed(p, st, in);
    if (st.holding && !was_holding && v_e > 0) out.gap_at_hold_s = d_r / in.own_speed_mps - (d_e / v_e + delta_s);
    if (d_r > p.hold_m) out.min_speed_far = std::min(out.min_speed_far, v_r);
    d_r -= v_r * 0.1;
    d_e -= v_e * 0.1;
    if (d_e <= 1.0 && out.ego_at_point_s < 0) out.ego_at_point_s = t + 0.1;
    if (d_r <= 0 && out.runner_at_point_s < 0) out.runner_at_point_s = t + 0.1;
  }
  return out;
}

// An ego that slows to half speed 60 m out is met all the same: on reaching the hold distance the
// runner is delta behind the ego's arrival; the last 25 m at base speed bring it ~1.6 s earlier
// (unsynchronised it would arrive at 13.75 s, 6 s before the ego).
TEST(ArrivalSync, AnEgoThatSlowsEarlyIsMetAllTheSame) {
  const Loop l = run_loop([](double, double d) { return d > 60.0 ? 8.0 : 4.0; }, 1.0);
  ASSERT_GT(l.ego_at_point_s, 0);
  ASSERT_GT(l.runner_at_point_s, 0);
  EXPECT_NEAR(l.gap_at_hold_s, 0.0, 0.3);
  EXPECT_NEAR(l.runner_at_point_s, l.ego_at_point_s + 1.0, 3.0) << l.runner_at_point_s << " " << l.ego_at_point_s;
  EXPECT_GT(l.runner_at_point_s, 17.0);
}

// An ego that stands 50 m before the point: the runner brakes too, but still passes (never frozen).
TEST(ArrivalSync, AWaitingEgoStillSeesTheRunnerPass) {
  const Loop l = run_loop([](double, double d) { return d > 50.0 ? 8.0 : 0.0; }, 0.0);
  EXPECT_LT(l.min_speed_far, 2.0);
  ASSERT_GT(l.runner_at_point_s, 0);
  EXPECT_LT(l.runner_at_point_s, 60.0) << l.runner_at_point_s;
  EXPECT_LT(l.ego_at_point_s, 0);  // the ego never got there
}

}  // namespace
}  // namespace autocast::planner
