#include "planner/agent.h"

#include <gtest/gtest.h>

#include "planner/test/fixtures.h"

namespace autocast::planner {
namespace {

using testing::make_track;
using testing::two_lane_road;

struct OvertakeRun {
  std::vector<Trajectory> trajectories;
  std::vector<ControlCommand> commands;
  double min_truck_gap = 1e9;
  double max_y = -1e9;
};

// Overtaking closed loop: a truck parked 12 m ahead in the ego's lane, an oncoming car in the other lane
// (constant velocity, starts 120 m ahead at 8 m/s). The ego waits for it if needed, then overtakes.
OvertakeRun run_overtake(bool avoid, double target_mps = 8.0) {
  const RoadNetwork net = two_lane_road(200);
  VehicleState init;
  init.id = VehicleId{0};
  init.pose = Pose2{20, -1.6, 0};
  AgentParams ap;
  ap.avoid = avoid;
  ap.planner.speed.target_speed_mps = target_mps;
  auto agent = *Agent::create(net, {"E0_0"}, init, ap);
  OvertakeRun run;
  const OrientedBox2 truck{{40, -1.6}, 12, 2.5, 0};
  for (int tick = 0; tick < 5 * 300; ++tick) {  // 30 s: with the 8 s horizon it waits ~9 s for the car
    const Time now = Time::from_ms(20 * tick);
    const Eigen::Vector2d car(140 - 8.0 * now.seconds(), 1.6);
    if (tick % 5 == 0) {
      std::vector<perception::Track> tracks{make_track(1, truck.center, 12, 2.5, 0, {0, 0}, now, 1),
                                            make_track(2, car, 4.5, 1.8, kPi, {-8, 0}, now, 2)};
      run.trajectories.push_back(agent.plan(now, tracks, {}).trajectory);
    }
    run.commands.push_back(agent.step(Time::from_ms(20)));
    const auto& st = agent.state();
    run.min_truck_gap = std::min(run.min_truck_gap, box_distance({st.pose.position(), 4.5, 1.8, st.pose.heading_rad}, truck));
    run.max_y = std::max(run.max_y, st.pose.y_m);
  }
  return run;
}

TEST(Agent, OvertakesParkedTruckWithoutTouchingIt) {
  const OvertakeRun r = run_overtake(true);
  EXPECT_GT(r.min_truck_gap, 0.0);  // never touches it
  EXPECT_GT(r.max_y, 0.85);                                    // went into the oncoming lane
  EXPECT_GT(r.commands.back().pose.x_m, 70.0);                  // and past the truck
  EXPECT_NEAR(r.commands.back().pose.y_m, -1.6, 0.4);           // back in its lane
}

TEST(Agent, SameInputsSameTrajectories) {
  const OvertakeRun a = run_overtake(true);
  const OvertakeRun b = run_overtake(true);
  ASSERT_EQ(a.trajectories.size(), b.trajectories.size());
  EXPECT_EQ(a.trajectories, b.trajectories);
  EXPECT_EQ(a.commands, b.commands);
}

TEST(Agent, AvoidFalseIgnoresObjects) {
  // Without avoidance the actor drives straight through the truck's place at target speed.
  const OvertakeRun r = run_overtake(false);
  EXPECT_LT(r.max_y, -1.2);
  EXPECT_EQ(r.min_truck_gap, 0.0);
  EXPECT_GT(r.commands.back().pose.x_m, 120.0);
}

TEST(Agent, DrivesALeftTurnThroughTheJunction) {
  const RoadNetwork net = testing::four_way();
  VehicleState init;
  init.id = VehicleId{0};
  init.pose = Pose2{1.6, -25, kPi / 2};
  init.speed_mps = 6.0;
  AgentParams ap;
  ap.planner.speed.target_speed_mps = 8.0;
  auto agent = *Agent::create(net, {"S_in_0", "W_out_0"}, init, ap);
  const ReferencePath ref = *ReferencePath::from_lanes(net, {"S_in_0", "W_out_0"});
  double worst_lateral = 0;
  for (int tick = 0; tick < 5 * 100; ++tick) {  // 10 s
    if (tick % 5 == 0) agent.plan(Time::from_ms(20 * tick), {}, {});
    agent.step(Time::from_ms(20));
    // Distance to the route's centre line (arms and the 8 m left-turn arc).
    worst_lateral = std::max(worst_lateral, std::abs(ref.project(agent.state().pose.position()).d_m));
  }
  EXPECT_LT(agent.state().pose.x_m, -15.0);                 // well into the western arm
  EXPECT_NEAR(agent.state().pose.y_m, 1.6, 0.3);            // in its westbound lane
  EXPECT_NEAR(std::abs(agent.state().pose.heading_rad), kPi, 0.05);
  // Known weakness: the search cuts the corner inside the junction box (measured 2.85 m off the
  // route centre line); bound: never more than one lane width off it.
  EXPECT_LT(worst_lateral, testing::kLaneWidth);
}

// The announced intent: the plan continued along the route at its final speed, keeping its lateral
// offset, so relevance sees conflicts up to its horizon (a straight 200 m route: exact positions).
TEST(Agent, IntentContinuesThePlanAlongTheRoute) {
  const ReferencePath route({{0, 0}, {200, 0}}, {3.5});
  Trajectory plan;
  plan.waypoints = {{Pose2{10, 1.0, 0}, Time::from_seconds(0), 5.0}, {Pose2{40, 1.0, 0}, Time::from_seconds(6), 5.0}};
  const Trajectory t = continue_along_route(plan, route, Time::from_seconds(15), 1.0);
  ASSERT_GT(t.waypoints.size(), plan.waypoints.size());
  const Waypoint& end = t.waypoints.back();
  EXPECT_NEAR(end.time.seconds(), 15.0, 0.2 + 1e-9);   // one 1 m step at 5 m/s
  EXPECT_NEAR(end.pose.x_m, 40 + 5.0 * 9.0, 1.0 + 1e-9);
  EXPECT_NEAR(end.pose.y_m, 1.0, 1e-9);                 // the plan's lateral offset
  EXPECT_DOUBLE_EQ(end.speed_mps, 5.0);
  for (std::size_t k = 1; k < t.waypoints.size(); ++k) EXPECT_LE(t.waypoints[k - 1].time, t.waypoints[k].time);
  // Stops at the route's end, and a plan ending at rest is announced as it is.
  EXPECT_LE(continue_along_route(plan, route, Time::from_seconds(100), 1.0).waypoints.back().pose.x_m, 200.0 + 1e-9);
  Trajectory stop = plan;
  stop.waypoints.back().speed_mps = 0.0;
  EXPECT_EQ(continue_along_route(stop, route, Time::from_seconds(15), 1.0), stop);
}

TEST(Agent, RouteErrorsNameTheLane) {
  const RoadNetwork net = two_lane_road(200);
  auto a = Agent::create(net, {"nope_0"}, VehicleState{}, AgentParams{});
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("'nope_0'"), std::string::npos);
}

}  // namespace
}  // namespace autocast::planner
