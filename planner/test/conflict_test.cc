#include "planner/conflict.h"

#include <gtest/gtest.h>

#include "planner/agent.h"
#include "planner/test/fixtures.h"

namespace autocast::planner {
namespace {

using testing::make_track;
using testing::two_lane_road;

TEST(Conflict, ConstantVelocityPredictionAndWindows) {
  ConflictParams p;  // the windows below are worked out for a 5 s horizon and no extra time margin
  p.horizon_s = 5.0;
  p.time_margin_s = 0.0;
  const Time now = Time::from_seconds(1);
  const auto o = predict_track(make_track(1, {0, 0}, 4, 2, 0, {5, 0}, now), now, p);
  ASSERT_EQ(o.boxes.size(), 51u);  // 5 s in 0.1 s steps, both ends
  EXPECT_NEAR(o.boxes[10].center.x(), 5.0, 1e-12);
  EXPECT_EQ(o.times[50], now + Time::from_seconds(5));
  // Ego waiting on the object's path: conflicts; the same place 3 s later than the object: the
  // windows (0.5 * (min(2, 6/5) + 2) = 1.6 s) no longer overlap.
  for (const auto& [ego_at_s, expect] : {std::pair{1.0, true}, std::pair{4.5, false}}) {
    Trajectory ego;
    ego.waypoints = {{Pose2{5, 0, 0}, now + Time::from_seconds(ego_at_s), 0.0}};
    const auto c = first_conflict(ego, {0.0}, 4.5, 1.8, {o}, p);
    EXPECT_EQ(c.has_value(), expect) << ego_at_s;
  }
  // Adjacent lane (3.2 m between centres): boxes 1.4 m apart > 0.8 m margin, never a conflict.
  Trajectory side;
  side.waypoints = {{Pose2{5, 3.2, kPi}, now + Time::from_seconds(1), 0.0}};
  EXPECT_FALSE(first_conflict(side, {0.0}, 4.5, 1.8, {o}, p).has_value());
}

// The ego (east at 5 m/s along y = 0) crosses the path of a car driving south on x = 30 at 10 m/s.
// The ego's box is within the 0.8 m margin of the car's lane for t in [5.21, 6.79] s (centre x from
// 26.05 to 33.95); the car is within the margin of the ego's lane for t in [8.0, 8.8] s. Windows:
// 0.5 * (min(2, 6/5) + 6/10) = 0.9 s plus the time margin. With a 1 s margin only ego waypoints
// from t = 6.1 s (x = 30.5, the body already in the car's lane) meet the car in time; the onset
// must still be where the ego first comes within the margin of the car's path, x = 26.05.
TEST(Conflict, OnsetIsTheEntryOfTheCrossingZone) {
  ConflictParams p;
  p.horizon_s = 10.0;
  p.time_margin_s = 1.0;
  const Time now{};
  const auto car = predict_track(make_track(1, {30, 83.95}, 4.5, 1.8, -kPi / 2, {0, -10}, now), now, p);
  Trajectory ego;
  std::vector<double> s;
  for (int i = 0; i <= 60; ++i) {
    ego.waypoints.push_back({Pose2{i * 1.0, 0, 0}, Time::from_seconds(i / 5.0), 5.0});
    s.push_back(i * 1.0);
  }
  const auto c = first_conflict(ego, s, 4.5, 1.8, {car}, p);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->s_m, 30 - 0.9 - 0.8 - 2.25, 0.1 + 1e-9);
  // Without the time margin the windows (0.9 s) never reach the 1.21 s gap: no conflict.
  p.time_margin_s = 0.0;
  EXPECT_FALSE(first_conflict(ego, s, 4.5, 1.8, {car}, p).has_value());
}

// A conflict that is no longer predicted for a moment (the object missing from one interval's
// tracks) is held at its place on the route for conflict_hold_s: the ego keeps planning its stop.
TEST(Planner, HoldsAVanishedConflictAtItsPlace) {
  const RoadNetwork net = two_lane_road(200);
  PlannerParams pp;
  pp.speed.target_speed_mps = 10.0;
  pp.conflict_hold_s = 1.0;
  auto planner = *Planner::create(net, *ReferencePath::from_lanes(net, {"E0_0"}), pp);
  const Time now = Time::from_seconds(1);
  EgoState ego{VehicleId{0}, Pose2{20, -1.6, 0}, 10.0, 4.5, 1.8};
  const Plan seen = planner.plan(now, ego, {make_track(3, {60, -40}, 4.5, 1.8, kPi / 2, {0, 10}, now)}, {});
  ASSERT_TRUE(seen.conflict.has_value());
  ASSERT_TRUE(seen.stop_s_m.has_value());
  // 0.5 s later, 5 m on, nothing in view: the stop stays at the same place along the road.
  ego.pose.x_m += 5.0;
  const Plan held = planner.plan(now + Time::from_ms(500), ego, {}, {});
  ASSERT_TRUE(held.conflict.has_value());
  ASSERT_TRUE(held.stop_s_m.has_value());
  EXPECT_NEAR(*held.stop_s_m, *seen.stop_s_m - 5.0, 0.3);
  EXPECT_LT(held.trajectory.waypoints.back().speed_mps, 1e-6);
  // After the hold (1 s since it was last predicted), the road is clear again.
  ego.pose.x_m += 1.0;
  const Plan clear = planner.plan(now + Time::from_ms(1600), ego, {}, {});
  EXPECT_FALSE(clear.conflict.has_value());
  // Without a hold it is forgotten at once.
  pp.conflict_hold_s = 0.0;
  auto forgetful = *Planner::create(net, *ReferencePath::from_lanes(net, {"E0_0"}), pp);
  ego.pose.x_m = 20;
  ASSERT_TRUE(forgetful.plan(now, ego, {make_track(3, {60, -40}, 4.5, 1.8, kPi / 2, {0, 10}, now)}, {}).conflict);
  ego.pose.x_m += 5.0;
  EXPECT_FALSE(forgetful.plan(now + Time::from_ms(500), ego, {}, {}).conflict.has_value());
}

enum class Source { kOwnTrack, kSharedTrack, kReceivedTrajectory };

struct CrossCase {
  const char* name;
  Source source;
};

class CrossingObject : public ::testing::TestWithParam<CrossCase> {};

// Closed loop, no SUMO: the ego drives east at 10 m/s; a car crosses the road northward at x = 60
// at 3 m/s (from y = -25). Plans every 100 ms, controller every 20 ms. The ego must stop with its
// centre at least stop_margin before the first conflicting waypoint (the point where its box would
// come within the conflict margin of the crossing car), and go on once the car has passed.
TEST_P(CrossingObject, StopsBeforeConflictPointAndGoesOn) {
  const auto c = GetParam();
  const RoadNetwork net = two_lane_road(200);
  VehicleState init;
  init.id = VehicleId{0};
  init.pose = Pose2{0, -1.6, 0};
  init.speed_mps = 10.0;
  AgentParams ap;
  ap.planner.speed.target_speed_mps = 10.0;
  auto agent = *Agent::create(net, {"E0_0"}, init, ap);

  const double cross_x = 60.0, v_obj = 3.0, y0 = -25.0;
  const double ego_len = 4.5, obj_w = 1.8;
  // The ego's box comes within margin of the crossing car's lane once its centre passes this x.
  const double conflict_x = cross_x - obj_w / 2 - ap.planner.conflict.margin_m - ego_len / 2;
  // Tolerance 0.5 m: the onset is refined to 0.1 m, but it moves back as the ego slows (its pass
  // window grows) while braking is replanned only every 100 ms.
  const double stop_limit_x = conflict_x - ap.planner.stop_margin_m + 0.5;

  double max_x_while_blocking = -1e9, min_gap = 1e9, min_gap_blocking = 1e9, min_speed = 1e9;
  for (int tick = 0; tick < 5 * 250; ++tick) {  // 25 s
    const Time now = Time::from_ms(20 * tick);
    const double t = now.seconds();
    const Eigen::Vector2d obj(cross_x, y0 + v_obj * t);
    if (tick % 5 == 0) {
      std::vector<perception::Track> tracks;
      std::vector<ReceivedTrajectory> received;
      if (c.source == Source::kReceivedTrajectory) {
        ReceivedTrajectory r;
        r.sender = VehicleId{7};
        for (int k = 0; k <= 60; ++k)
          r.trajectory.waypoints.push_back(
              {Pose2{cross_x, obj.y() + v_obj * 0.1 * k, kPi / 2}, now + Time::from_ms(100 * k), v_obj});
        received.push_back(r);
      } else {
        tracks.push_back(make_track(3, obj, 4.5, obj_w, kPi / 2, {0, v_obj}, now, 7, c.source == Source::kSharedTrack));
      }
      agent.plan(now, tracks, received);
    }
    agent.step(Time::from_ms(20));
    const auto& st = agent.state();
    // "Blocking": the crossing car's box is within the conflict margin of the ego's lane strip
    // (ego box y in [-2.5, -0.7]), i.e. its centre y in (-2.5 - 0.8 - 2.25, -0.7 + 0.8 + 2.25).
    const double oy = y0 + v_obj * (t + 0.02);
    const bool blocking = oy > -2.5 - 0.8 - 2.25 && oy < -0.7 + 0.8 + 2.25;
    const OrientedBox2 eb{st.pose.position(), ego_len, 1.8, st.pose.heading_rad};
    const OrientedBox2 ob{Eigen::Vector2d(cross_x, oy), 4.5, obj_w, kPi / 2};
    if (blocking) {
      max_x_while_blocking = std::max(max_x_while_blocking, st.pose.x_m);
      min_gap_blocking = std::min(min_gap_blocking, box_distance(eb, ob));
    }
    min_gap = std::min(min_gap, box_distance(eb, ob));
    min_speed = std::min(min_speed, st.speed_mps);
  }
  EXPECT_LT(min_speed, 0.05) << c.name << ": the ego never stopped";
  EXPECT_LE(max_x_while_blocking, stop_limit_x) << c.name;
  // While it crosses: at least stop margin + conflict margin (less the 0.5 m tolerance) between the boxes.
  EXPECT_GE(min_gap_blocking, ap.planner.stop_margin_m + ap.planner.conflict.margin_m - 0.5) << c.name;
  // Moving on only once the windows no longer overlap: never closer than the conflict margin (less 0.3 m).
  EXPECT_GE(min_gap, ap.planner.conflict.margin_m - 0.3) << c.name;
  EXPECT_GT(agent.state().pose.x_m, 100.0) << c.name << ": did not go on";
}

INSTANTIATE_TEST_SUITE_P(Sources, CrossingObject,
                         ::testing::Values(CrossCase{"own_track", Source::kOwnTrack},
                                           CrossCase{"shared_track", Source::kSharedTrack},
                                           CrossCase{"received_trajectory", Source::kReceivedTrajectory}),
                         [](const auto& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace autocast::planner
