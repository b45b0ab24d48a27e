// The planner's grid on long routes: a window round the ego that moves with it (issue 37), planning as
// the whole route's grid does where both cover the road, and the whole route's grid as before where
// the route fits a window.
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "planner/planner.h"
#include "planner/test/fixtures.h"

namespace autocast::planner {
namespace {

using testing::kLaneWidth;
using testing::make_lane;
using testing::make_track;
using testing::two_lane_road;

// One lane each way from (0, 0) along the diagonal, length_m long: its bounding box is length_m / sqrt 2
// on a side, so a 10 km one needs 200 million cells of 0.5 m.
RoadNetwork diagonal_road(double length_m) {
  const double a = length_m / std::sqrt(2.0), o = kLaneWidth / 2 / std::sqrt(2.0);
  RoadNetwork net;
  net.lanes.push_back(make_lane("E0_0", {{o, -o}, {a + o, a - o}}));
  net.lanes.push_back(make_lane("-E0_0", {{a - o, a + o}, {-o, o}}));
  net.min_xy = {-2 * o, -2 * o};
  net.max_xy = {a + 2 * o, a + 2 * o};
  return net;
}

PlannerParams params(double sensor_range_m) {
  PlannerParams pp;
  pp.speed.target_speed_mps = 25.0;
  pp.sensor_range_m = sensor_range_m;
  return pp;
}

TEST(MovingGrid, ARouteThatFitsAWindowKeepsTheWholeRouteGrid) {
  const RoadNetwork net = two_lane_road(200);
  const PlannerParams pp = params(100);
  Planner p = *Planner::create(net, *ReferencePath::from_lanes(net, {"E0_0"}), pp);
  EXPECT_FALSE(p.moving_grid());
  // The route's bounding box grown by the grid margin, as before.
  EXPECT_EQ(p.grid().origin(), Eigen::Vector2d(-20, -1.6 - 20));
  EXPECT_EQ(p.grid().nx(), 480);
  EXPECT_EQ(p.grid().ny(), 80);
  const Plan plan = p.plan(Time::from_seconds(1), EgoState{VehicleId{0}, Pose2{20, -1.6, 0}, 10.0, 4.5, 1.8}, {}, {});
  EXPECT_FALSE(plan.grid_moved);
  EXPECT_TRUE(plan.path.found);
}

// A 10 km diagonal motorway (200 million cells as one grid: refused before): a window of bounded
// size follows the ego to the end of the route, every plan reaching its goal.
TEST(MovingGrid, ALongRouteIsDrivenInAWindowThatFollowsTheEgo) {
  const RoadNetwork net = diagonal_road(10000);
  const ReferencePath route = *ReferencePath::from_lanes(net, {"E0_0"});
  const PlannerParams pp = params(100);
  auto created = Planner::create(net, route, pp);
  ASSERT_TRUE(created) << created.error().message;
  Planner p = std::move(*created);
  ASSERT_TRUE(p.moving_grid());
  std::int64_t most_cells = 0;
  int moved = 0;
  Time now = Time::from_seconds(1);
  for (double s = 20; s < route.length_m() - 60; s += 25, now = now + Time::from_ms(1000)) {
    const Eigen::Vector2d at = route.point_at(s);
    const EgoState ego{VehicleId{0}, Pose2{at.x(), at.y(), route.heading_at(s)}, 25.0, 4.5, 1.8};
    const Plan plan = p.plan(now, ego, {}, {});
    moved += plan.grid_moved;
    most_cells = std::max<std::int64_t>(most_cells, std::int64_t{p.grid().nx()} * p.grid().ny());
    ASSERT_GE(p.grid().cell_of(at), 0) << "s = " << s;
    ASSERT_TRUE(plan.path.found) << "s = " << s;
    ASSERT_GT(plan.path.expansions, 0) << "s = " << s;  // searched on the grid, not the reference fallback
    EXPECT_GE(route.project(plan.path.points.back().pose.position()).s_m, plan.goal_s_m - 1.0) << "s = " << s;
  }
  EXPECT_EQ(moved, p.grid_rebuilds());
  EXPECT_GT(moved, 20);  // 10 km in windows of a few hundred metres
  // Twice the plan's reach (6 s at 25 m/s + step + margin) plus the margin behind, grown by the
  // LiDAR's 100 m: about 570 m on a side along the diagonal.
  EXPECT_LT(most_cells, 1'500'000);
}

// Where both grids cover the road, the window plans as the whole route's grid: an ego overtaking
// parked trucks with an oncoming car, tick by tick along a 3 km road, gets the same trajectories.
TEST(MovingGrid, TheWindowPlansAsTheWholeRouteGrid) {
  const double length = 3000;
  const RoadNetwork net = two_lane_road(length);
  const ReferencePath route = *ReferencePath::from_lanes(net, {"E0_0"});
  PlannerParams pp = params(0);  // reach = grid margin: a window much smaller than the route's grid
  auto windowed = *Planner::create(net, route, pp);
  ASSERT_TRUE(windowed.moving_grid());
  DrivableGrid whole = *DrivableGrid::from_network(net, {-20, -21.6}, {length + 20, 21.6}, pp.cell_m);
  whole.keep_off_road_edge(pp.obstacles.ego_half_width_m - pp.road_overhang_m);
  Planner fixed(std::move(whole), route, pp);
  Time now = Time::from_seconds(1);
  int compared = 0, overtaking = 0;
  for (double x = 20; x < length - 40; x += 5, now = now + Time::from_ms(500)) {
    const EgoState ego{VehicleId{0}, Pose2{x, -1.6, 0}, 10.0, 4.5, 1.8};
    // A parked truck 30 m ahead of every 400 m mark, and a car coming the other way.
    const double truck = std::floor(x / 400) * 400 + 430;
    const std::vector<perception::Track> tracks{make_track(1, {truck, -1.6}, 12, 2.5, 0, {0, 0}, now),
                                                make_track(2, {x + 150, 1.6}, 4.5, 1.8, kPi, {-8, 0}, now)};
    const Plan a = windowed.plan(now, ego, tracks, {});
    const Plan b = fixed.plan(now, ego, tracks, {});
    ASSERT_EQ(a.path.found, b.path.found) << "x = " << x;
    ASSERT_EQ(a.path.points.size(), b.path.points.size()) << "x = " << x;
    for (std::size_t k = 0; k < a.path.points.size(); ++k)
      ASSERT_LT((a.path.points[k].pose.position() - b.path.points[k].pose.position()).norm(), 1e-6) << "x = " << x;
    ASSERT_EQ(a.trajectory.waypoints.size(), b.trajectory.waypoints.size()) << "x = " << x;
    for (std::size_t k = 0; k < a.trajectory.waypoints.size(); ++k)
      ASSERT_NEAR(a.trajectory.waypoints[k].speed_mps, b.trajectory.waypoints[k].speed_mps, 1e-6) << "x = " << x;
    ++compared;
    overtaking += a.path.uses_oncoming;
  }
  EXPECT_GT(windowed.grid_rebuilds(), 5);
  EXPECT_GT(overtaking, 10);  // the comparison covers pull-outs, not only straight driving
  EXPECT_GT(compared, 500);
}

// The rectangle's cells are those of a grid over a larger one, where they overlap on one lattice: the
// lanes and junctions skipped as missing it marked none of its cells.
TEST(MovingGrid, APartOfTheMapRasterisesAsTheWholeMapThere) {
  const RoadNetwork net = testing::four_way();
  const DrivableGrid all = *DrivableGrid::from_network(net, {-30, -30}, {30, 30}, 0.5);
  const DrivableGrid part = *RoadRaster(net).grid({-30, -5}, {-5, 20}, 0.5, 4'000'000);
  ASSERT_EQ(part.nx(), 50);
  ASSERT_EQ(part.ny(), 50);
  int drivable = 0;
  for (int iy = 0; iy < part.ny(); ++iy)
    for (int ix = 0; ix < part.nx(); ++ix) {
      const int a = all.index(ix, iy + 50), b = part.index(ix, iy);
      ASSERT_EQ(all.drivable(a), part.drivable(b));
      ASSERT_EQ(all.lane_count(a), part.lane_count(b));
      drivable += part.drivable(b);
    }
  EXPECT_GT(drivable, 100);
}

// Too large even as a window: the message names what the user can change.
TEST(MovingGrid, AWindowOverTheLimitNamesTheParametersToChange) {
  const RoadNetwork net = diagonal_road(10000);
  PlannerParams pp = params(400);
  pp.max_grid_cells = 1'000'000;
  const auto p = Planner::create(net, *ReferencePath::from_lanes(net, {"E0_0"}), pp);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("lidar.range_m"), std::string::npos) << p.error().message;
  EXPECT_NE(p.error().message.find("speed"), std::string::npos) << p.error().message;
  EXPECT_NE(p.error().message.find("limit of 1000000"), std::string::npos) << p.error().message;
}

}  // namespace
}  // namespace autocast::planner
