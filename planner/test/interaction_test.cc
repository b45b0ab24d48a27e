// How a planner treats the others around it when they stand, queue or keep their lane: the cases
// behind the overtaking scenario's standoffs (a car that stopped for the ego, the cars queued behind
// it, a lane-keeping stream) and one self-filter mistake.
#include <algorithm>

#include <gtest/gtest.h>

#include "planner/path_search.h"
#include "planner/planner.h"
#include "planner/test/fixtures.h"

namespace autocast::planner {
namespace {

using testing::make_track;
using testing::two_lane_road;

// Standing cars across both lanes, centred at x: no way through.
std::vector<perception::Track> both_lanes_blocked_at(double x, Time now) {
  return {make_track(1, {x, -1.6}, 4.5, 1.8, 0, {0, 0}, now), make_track(2, {x, 1.6}, 4.5, 1.8, kPi, {0, 0}, now)};
}

Planner make_planner(const PlannerParams& pp) {
  const RoadNetwork net = two_lane_road(200);
  return *Planner::create(net, *ReferencePath::from_lanes(net, {"E0_0"}), pp);
}

// A car predicted at constant velocity queues behind a standing one instead of driving through it:
// an oncoming car at 8 m/s, 30 m behind a stopped car in its lane, is predicted to stop short of it.
TEST(Interaction, PredictedCarQueuesBehindAStandingOne) {
  PlannerParams pp;
  pp.speed.target_speed_mps = 8.0;
  Planner planner = make_planner(pp);
  const Time now = Time::from_seconds(1);
  const EgoState ego{VehicleId{0}, Pose2{20, -1.6, 0}, 0.0, 4.5, 1.8};
  const OrientedBox2 standing{{60, 1.6}, 4.5, 1.8, kPi};
  const Plan plan = planner.plan(now, ego,
                                 {make_track(1, standing.center, 4.5, 1.8, kPi, {0, 0}, now),
                                  make_track(2, {90, 1.6}, 4.5, 1.8, kPi, {-8, 0}, now)},
                                 {});
  ASSERT_EQ(plan.predicted.size(), 1u);
  const PredictedObject& follower = plan.predicted.front();
  EXPECT_NEAR(follower.boxes[5].center.x(), 90 - 8 * 0.5, 1e-9);  // drives on...
  for (const auto& b : follower.boxes) EXPECT_FALSE(boxes_intersect(b, standing));  // ...never into it
  EXPECT_EQ(follower.speeds_mps.back(), 0.0);
  // Stopped within one prediction step (0.8 m at 8 m/s) of the standing car's rear.
  EXPECT_LT(box_distance(follower.boxes.back(), standing), 8.0 * pp.conflict.step_s + 1e-9);
}

// A standing object's box that starts on the mover (a fragment of it, a stale copy) does not stop it.
TEST(Interaction, AStandingPieceOfTheMoverDoesNotStopIt) {
  Planner planner = make_planner(PlannerParams{});
  const Time now = Time::from_seconds(1);
  const EgoState ego{VehicleId{0}, Pose2{20, -1.6, 0}, 0.0, 4.5, 1.8};
  const Plan plan = planner.plan(now, ego,
                                 {make_track(1, {90.5, 1.6}, 1.5, 1.8, kPi, {0, 0}, now),
                                  make_track(2, {90, 1.6}, 4.5, 1.8, kPi, {-8, 0}, now)},
                                 {});
  ASSERT_EQ(plan.predicted.size(), 1u);
  EXPECT_NEAR(plan.predicted.front().boxes.back().center.x(), 90 - 8 * PlannerParams{}.conflict.horizon_s, 1e-6);
}

// The self filter drops views of the ego, not everything centred near it: a blob of a truck and the
// car beside it whose centre lies on the ego's side still blocks the grid.
TEST(Interaction, AnObjectLargerThanTheEgoIsNotTheEgo) {
  Planner planner = make_planner(PlannerParams{});
  const Time now = Time::from_seconds(1);
  const EgoState ego{VehicleId{0}, Pose2{40, -1.6, 0}, 0.0, 4.5, 1.8};
  const Plan blob = planner.plan(now, ego, {make_track(1, {40.5, -0.6}, 13.9, 3.4, 0, {0, 0}, now)}, {});
  EXPECT_GT(blob.blocked_cells, 0);
  // Another's view of the ego itself (its rear half, inside its outline) is still dropped.
  const Plan self = planner.plan(now, ego, {make_track(2, {39, -1.6}, 2.0, 1.8, 0, {0, 0}, now)}, {});
  EXPECT_EQ(self.blocked_cells, 0);
}

// A car waiting at the end of a blocked path holds where it stands: replanned every tick, the
// braking-limit overshoot of a stop that close used to move it a few millimetres per tick.
TEST(Interaction, WaitingAtABlockedPathHoldsStill) {
  PlannerParams pp;
  pp.speed.target_speed_mps = 8.0;
  Planner planner = make_planner(pp);
  const Time now = Time::from_seconds(1);
  // Both lanes blocked 4 m ahead of the ego's front: no path, and it is already at the partial path's end.
  const std::vector<perception::Track> wall = both_lanes_blocked_at(31, now);
  const EgoState ego{VehicleId{0}, Pose2{25, -1.6, 0}, 0.07, 4.5, 1.8};
  const Plan plan = planner.plan(now, ego, wall, {});
  ASSERT_FALSE(plan.path.found);
  for (const auto& w : plan.trajectory.waypoints) {
    EXPECT_EQ(w.pose, ego.pose);
    EXPECT_EQ(w.speed_mps, 0.0);
  }
}

// With no way to the goal, a car drives no further into the gap than it needs to stop: the partial
// path (which runs on to the blocked cells 20 m ahead) is cut at the planned stopping distance.
TEST(Interaction, NoPathStopsWithinTheStoppingDistance) {
  PlannerParams pp;
  pp.speed.target_speed_mps = 8.0;
  Planner planner = make_planner(pp);
  const Time now = Time::from_seconds(1);
  const std::vector<perception::Track> wall = both_lanes_blocked_at(50, now);
  const EgoState ego{VehicleId{0}, Pose2{20, -1.6, 0}, 6.0, 4.5, 1.8};
  const Plan plan = planner.plan(now, ego, wall, {});
  ASSERT_FALSE(plan.path.found);
  const double stop_m = 6.0 * 6.0 / (2 * pp.speed.stop_decel_mps2) + pp.speed.waypoint_spacing_m;
  EXPECT_LE(plan.path.points.back().s_m, stop_m + 1e-9);
  EXPECT_LT(plan.trajectory.waypoints.back().pose.x_m, 20 + stop_m + 0.5);
  EXPECT_EQ(plan.trajectory.waypoints.back().speed_mps, 0.0);
}

// A car standing beside a parked truck closer than the clearance (it pulled out past the corner and
// the truck's box then grew) has no way on at full clearance; at walking pace it creeps on with the
// clearance dropped, no faster than the crawl speed. With crawling off it stays put.
TEST(Interaction, ACarTooCloseToATruckCreepsOn) {
  const Time now = Time::from_seconds(1);
  // Truck 12 x 2.5 m at (40, -1.6): its side at y = -0.35. Ego 4.5 x 1.8 m: body discs of radius
  // hypot(0.75, 0.9) = 1.17 m, so its centre needs y >= 1.62 at 0.8 m clearance (cells from y = 1.5
  // on are free on the 0.5 m grid) and y >= 0.82 at none (from y = 1.0 on).
  const std::vector<perception::Track> truck{make_track(1, {40, -1.6}, 12, 2.5, 0, {0, 0}, now)};
  const EgoState ego{VehicleId{0}, Pose2{38, 1.2, 0}, 0.0, 4.5, 1.8};
  PlannerParams pp;
  pp.speed.target_speed_mps = 8.0;
  pp.obstacles.clearance_m = 0.8;
  Planner creeping = make_planner(pp);
  const Plan plan = creeping.plan(now, ego, truck, {});
  ASSERT_TRUE(plan.path.found);
  EXPECT_TRUE(plan.crawl);
  double fastest = 0.0;
  for (const auto& w : plan.trajectory.waypoints) fastest = std::max(fastest, w.speed_mps);
  EXPECT_GT(fastest, 0.5);
  EXPECT_LE(fastest, pp.crawl_speed_mps + 1e-9);
  EXPECT_GT(plan.trajectory.waypoints.back().pose.x_m, 40.0);
  pp.crawl_speed_mps = 0.0;
  Planner stuck = make_planner(pp);
  const Plan held = stuck.plan(now, ego, truck, {});
  EXPECT_FALSE(held.path.found);
  EXPECT_FALSE(held.crawl);
}

// A lane-keeping car never plans through the oncoming lane: behind a parked truck it stops, where
// the same search that may use the oncoming lane goes round.
TEST(Interaction, ALaneKeepingCarStopsBehindAParkedTruck) {
  const RoadNetwork net = two_lane_road(200);
  DrivableGrid grid = *DrivableGrid::from_network(net, {-5, -10}, {205, 10}, 0.5);
  const ReferencePath ref = *ReferencePath::from_lanes(net, {"E0_0"});
  const RouteField field(grid, ref);
  grid.block_tracks({make_track(1, {40, -1.6}, 12, 2.5, 0, {0, 0}, Time{})}, Time{}, ObstacleParams{});
  SearchParams sp;
  const PathResult round = search_path(grid, field, ref, Pose2{20, -1.6, 0}, 3.0, 80.0, sp);
  ASSERT_TRUE(round.found);
  EXPECT_TRUE(round.uses_oncoming);
  sp.allow_oncoming = false;
  const PathResult kept = search_path(grid, field, ref, Pose2{20, -1.6, 0}, 3.0, 80.0, sp);
  EXPECT_FALSE(kept.found);
  EXPECT_FALSE(kept.uses_oncoming);
  for (const auto& q : kept.points) EXPECT_LT(q.pose.y_m, 0.0);
  EXPECT_LT(kept.points.back().pose.x_m, 40 - 6);
}

// Predicted along its lane, a car drifting toward the lane line keeps to its lane (the along-lane
// part of its velocity); predicted straight on, its 8 s extrapolation crosses into the other lane.
TEST(Interaction, PredictionAlongLanesKeepsACarInItsLane) {
  const Time now = Time::from_seconds(1);
  const EgoState ego{VehicleId{0}, Pose2{150, 1.6, kPi}, 8.0, 4.5, 1.8};
  const perception::Track drifting = make_track(1, {60, -1.6}, 4.5, 1.8, 0.1, {8, 0.8}, now);
  PlannerParams pp;
  pp.speed.target_speed_mps = 8.0;
  const RoadNetwork net = two_lane_road(200);
  auto straight = *Planner::create(net, *ReferencePath::from_lanes(net, {"-E0_0"}), pp);
  const Plan s = straight.plan(now, ego, {drifting}, {});
  ASSERT_EQ(s.predicted.size(), 1u);
  EXPECT_GT(s.predicted.front().boxes.back().center.y(), 0.0);
  pp.predict_along_lanes = true;
  auto along = *Planner::create(net, *ReferencePath::from_lanes(net, {"-E0_0"}), pp);
  const Plan a = along.plan(now, ego, {drifting}, {});
  ASSERT_EQ(a.predicted.size(), 1u);
  for (const auto& b : a.predicted.front().boxes) EXPECT_NEAR(b.center.y(), -1.6, 1e-9);
  const double along_speed = std::hypot(8.0, 0.8) * std::cos(std::atan2(0.8, 8.0));
  EXPECT_NEAR(a.predicted.front().speeds_mps.front(), along_speed, 1e-9);
  EXPECT_NEAR(a.predicted.front().boxes[10].center.x(), 60 + along_speed * 1.0, 1e-6);
  EXPECT_FALSE(a.conflict.has_value());
}

}  // namespace
}  // namespace autocast::planner

namespace autocast::planner {
namespace {

// An ego at the stop line about to turn left, a car coming straight from the opposite arm at 8 m/s
// one lane further out (as in the scenarios' two-lane arms: its path crosses the ego's deep in the turn):
// the ego yields, and where it stops its whole body keeps yield_clearance_m from the car's predicted
// path (the near misses of the left-turn scenario: the stop was 2 m back along the turning path only,
// which left the front corner ~1 m from the passing car).
double stop_clearance(double yield_clearance_m) {
  const RoadNetwork net = testing::four_way();
  PlannerParams pp;
  pp.speed.target_speed_mps = 5.0;
  pp.yield_clearance_m = yield_clearance_m;
  Planner planner = *Planner::create(net, *ReferencePath::from_lanes(net, {"S_in_0", "W_out_0"}), pp);
  const Time now = Time::from_seconds(1);
  const EgoState ego{VehicleId{0}, Pose2{1.6, -8.0, kPi / 2}, 3.0, 4.6, 1.9};
  const std::vector<perception::Track> car{make_track(7, {-4.2, 20.0}, 4.6, 1.9, -kPi / 2, {0, -8.0}, now, 7)};
  const Plan plan = planner.plan(now, ego, car, {});
  EXPECT_TRUE(plan.conflict && plan.stop_s_m);
  if (!plan.conflict || plan.trajectory.empty()) return -1.0;
  const Pose2 stop = plan.trajectory.waypoints.back().pose;  // held at the stop
  const OrientedBox2 body{stop.position(), ego.length_m, ego.width_m, stop.heading_rad};
  double closest = 1e9;
  for (const auto& b : plan.predicted[plan.conflict->object].boxes) closest = std::min(closest, box_distance(body, b));
  return closest;
}

TEST(Interaction, AYieldingTurnKeepsItsWholeBodyClearOfTheCrossingPath) {
  EXPECT_GE(stop_clearance(2.0), 2.0 - 0.05);
  // Without it (the old stop) the body came closer than the 2 m near-miss distance.
  EXPECT_LT(stop_clearance(0.0), 2.0);
}

}  // namespace
}  // namespace autocast::planner
