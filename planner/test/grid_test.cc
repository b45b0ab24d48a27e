#include "planner/grid.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "planner/test/fixtures.h"

namespace autocast::planner {
namespace {

using testing::make_track;
using testing::two_lane_road;

DrivableGrid road_grid() {
  const RoadNetwork net = two_lane_road(100);
  return *DrivableGrid::from_network(net, {-5, -10}, {105, 10}, 0.5);
}

struct TravelCase {
  Eigen::Vector2d p;
  double heading;
  Travel expected;
};

TEST(DrivableGrid, LaneDirections) {
  const DrivableGrid g = road_grid();
  const TravelCase cases[] = {
      {{50, -1.6}, 0.0, Travel::kWith},          // eastbound lane, eastbound
      {{50, -1.6}, kPi, Travel::kOncoming},      // against it
      {{50, 1.6}, kPi, Travel::kWith},           // westbound lane
      {{50, 1.6}, 0.3, Travel::kOncoming},       // overtaking, slightly angled
      {{50, -1.6}, kPi / 2, Travel::kNone},      // straight across the road
      {{50, 5.0}, 0.0, Travel::kNone},           // off the road
  };
  for (const auto& c : cases) {
    const int cell = g.cell_of(c.p);
    ASSERT_GE(cell, 0);
    EXPECT_EQ(g.travel(cell, c.heading, 0.9), c.expected) << c.p.transpose() << " heading " << c.heading;
  }
  EXPECT_FALSE(g.drivable(g.cell_of({50, 3.3})));
  EXPECT_TRUE(g.drivable(g.cell_of({50, 2.9})));  // cell centre 2.75
  EXPECT_EQ(g.cell_of({-6, 0}), -1);
}

TEST(DrivableGrid, KeepsTheCentreOffTheRoadEdge) {
  DrivableGrid g = road_grid();  // road edges at y = +-3.2; cell centres at +-0.25, +-0.75, ..., +-2.75
  ASSERT_TRUE(g.drivable(g.cell_of({50, 2.75})));
  // The outermost row of cells (centres 0.45 m from the edge) goes, and the lanes' end columns.
  EXPECT_GT(g.keep_off_road_edge(0.5), 0);
  for (double y : {2.75, -2.75}) EXPECT_FALSE(g.drivable(g.cell_of({50, y}))) << y;
  for (double y : {2.25, -2.25, 0.25, -0.25}) EXPECT_TRUE(g.drivable(g.cell_of({50, y}))) << y;
  EXPECT_EQ(g.keep_off_road_edge(0.0), 0);

  // Two lanes rasterised with one unmarked row of cells between them (centre y = 0.25): a gap inside
  // the road, not an edge; the outer rows go as before.
  DrivableGrid gap({0, -5}, {20, 5}, 0.5);
  // The lanes span the grid lengthwise: the grid's own border is not a road edge.
  gap.add_lane({{0, -1.575}, {20, -1.575}}, 2.95);  // cell centres -2.75 .. -0.25
  gap.add_lane({{0, 1.775}, {20, 1.775}}, 2.55);    // cell centres 0.75 .. 2.75
  ASSERT_FALSE(gap.drivable(gap.cell_of({10, 0.25})));
  EXPECT_EQ(gap.keep_off_road_edge(0.45), 2 * 40);
  for (double y : {-0.25, 0.75, -2.25, 2.25}) EXPECT_TRUE(gap.drivable(gap.cell_of({10, y}))) << y;
  for (double y : {-2.75, 2.75}) EXPECT_FALSE(gap.drivable(gap.cell_of({10, y}))) << y;
}

TEST(DrivableGrid, ParseErrorsNameTheValue) {
  const RoadNetwork net = two_lane_road(100);
  auto bad = DrivableGrid::from_network(net, {0, 0}, {10, 10}, -1.0);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("cell_m"), std::string::npos);
  auto huge = DrivableGrid::from_network(net, {0, 0}, {1e5, 1e5}, 0.5);
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.error().message.find("exceed"), std::string::npos);
}

TEST(DrivableGrid, ObstaclesDilatedByHalfWidthMarginAndAge) {
  DrivableGrid g = road_grid();
  ObstacleParams p;  // blocked: half width 0.9 m; margin zone 0.5 m beyond
  p.clearance_m = 0.0;  // the figures below are for no extra clearance (the run's 0.3 m is tested after)
  const Time now = Time::from_seconds(10);
  // Parked truck 10 x 2.5 m centred at (50, -1.6).
  g.block_tracks({make_track(1, {50, -1.6}, 10, 2.5, 0, {0, 0}, now)}, now, p);
  // Test points are cell centres (x.25 / x.75). Blocked away from the corners: x in [44.1, 55.9],
  // y in [-3.75, 0.55]; margin zone: x in [43.6, 56.4], y in [-4.25, 1.05].
  EXPECT_TRUE(g.blocked(g.cell_of({55.75, -1.75})));
  EXPECT_FALSE(g.blocked(g.cell_of({56.25, -1.75})));
  EXPECT_TRUE(g.in_margin(g.cell_of({56.25, -1.75})));
  EXPECT_FALSE(g.in_margin(g.cell_of({56.75, -1.75})));
  EXPECT_TRUE(g.blocked(g.cell_of({50.25, 0.25})));
  EXPECT_FALSE(g.blocked(g.cell_of({50.25, 0.75})));
  EXPECT_TRUE(g.in_margin(g.cell_of({50.25, 0.75})));
  EXPECT_FALSE(g.in_margin(g.cell_of({50.25, 1.25})));
  EXPECT_TRUE(g.blocked(g.cell_of({44.25, -3.25})));
  // Rounded at the corners: the rear-left corner is (55, -0.35); (55.75, 0.25) is 0.96 m from it, so
  // free (a rectangle grown by 0.9 m would block it), (55.25, 0.25) 0.65 m, so blocked.
  EXPECT_FALSE(g.blocked(g.cell_of({55.75, 0.25})));
  EXPECT_TRUE(g.in_margin(g.cell_of({55.75, 0.25})));
  EXPECT_TRUE(g.blocked(g.cell_of({55.25, 0.25})));
  // A moving car is left to conflict prediction.
  g.clear_obstacles();
  g.block_tracks({make_track(2, {50, 1.6}, 4.5, 1.8, kPi, {-10, 0}, now)}, now, p);
  EXPECT_EQ(g.blocked_count(), 0);
  // A received object 0.5 s old grows by 0.5 s * 2 m/s = 1 m more than an own one.
  for (const bool shared : {false, true}) {
    g.clear_obstacles();
    auto t = make_track(3, {50, -1.6}, 4, 2, 0, {0, 0}, now, -1, shared);
    t.age = Time::from_ms(500);
    g.block_tracks({t}, now, p);
    // Blocked own: x up to 52 + 0.9 = 52.9; shared: up to 53.9.
    EXPECT_EQ(g.blocked(g.cell_of({53.75, -1.75})), shared);
    EXPECT_TRUE(g.blocked(g.cell_of({52.75, -1.75})));
  }
  // The run's default 0.3 m clearance: the truck's blocked side reaches y = 0.55 + 0.3 = 0.85.
  g.clear_obstacles();
  g.block_tracks({make_track(1, {50, -1.6}, 10, 2.5, 0, {0, 0}, now)}, now, ObstacleParams{});
  EXPECT_TRUE(g.blocked(g.cell_of({50.25, 0.75})));
  EXPECT_FALSE(g.blocked(g.cell_of({50.25, 1.25})));
}

TEST(RouteField, ProgressAndOffset) {
  const DrivableGrid g = road_grid();
  const ReferencePath ref({{0, -1.6}, {100, -1.6}}, {3.2});
  const RouteField f(g, ref);
  const int c = g.cell_of({40.1, -0.1});
  ASSERT_TRUE(f.known(c));
  EXPECT_NEAR(f.s_m(c), 40.25, 1e-4);  // cell centre (40.25, -0.25)
  EXPECT_NEAR(f.d_m(c), 1.35, 1e-4);
  EXPECT_FALSE(f.known(g.cell_of({40, 9.9})));
}

TEST(ReferencePath, InsertsJunctionLaneAndProjects) {
  const RoadNetwork net = testing::four_way();
  // South arm northbound, then the west arm's outgoing lane: the left-turn lane from the south is inserted.
  const auto ref = ReferencePath::from_lanes(net, {"S_in_0", "W_out_0"});
  ASSERT_TRUE(ref.ok()) << ref.error().message;
  const double quarter = kPi / 2 * 8.0;  // left-turn arc radius 8 m (as a 12-segment polygon, slightly shorter)
  EXPECT_NEAR(ref->length_m(), 23.6 + quarter + 23.6, 0.05);
  EXPECT_NEAR(ref->heading_at(5.0), kPi / 2, 1e-9);
  EXPECT_NEAR(std::abs(ref->heading_at(ref->length_m() - 1.0)), kPi, 1e-9);
  const PathProjection p = ref->project({2.6, -20.0});  // 1 m right of the northbound centre line
  EXPECT_NEAR(p.s_m, 10.0, 1e-9);
  EXPECT_NEAR(p.d_m, -1.0, 1e-9);
  // Unknown lanes are an error naming the lane.
  const auto bad = ReferencePath::from_lanes(net, {"S_in_0", "X_0"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("'X_0'"), std::string::npos);
}

TEST(DrivableGrid, JunctionLanesGiveTurningDirections) {
  const RoadNetwork net = testing::four_way();
  const DrivableGrid g = *DrivableGrid::from_network(net, {-30, -30}, {30, 30}, 0.5);
  // Inside the junction outline every direction is drivable; lanes still overlap there.
  const int c = g.cell_of({1.0, -1.0});
  ASSERT_GE(c, 0);
  EXPECT_GE(g.lane_count(c), 2);
  for (const double h : {0.0, kPi / 4, kPi / 2, kPi, -kPi / 2}) EXPECT_EQ(g.travel(c, h, 0.9), Travel::kWith) << h;
  // Just outside it, on the southern arm's northbound lane, southbound is oncoming.
  EXPECT_EQ(g.travel(g.cell_of({1.6, -7.0}), -kPi / 2, 0.9), Travel::kOncoming);
  EXPECT_FALSE(g.drivable(g.cell_of({-7.0, -7.0})));  // the corner outside the box and the lanes
  // On the southern arm (x = 1.6 northbound only) eastbound is across the road.
  EXPECT_EQ(g.travel(g.cell_of({1.6, -20.0}), 0.0, 0.9), Travel::kNone);
}

TEST(BodyDiscs, CoverTheWholeRectangle) {
  // A 4.6 x 1.9 m car: discs at 0 and +-1.533 m of radius hypot(0.767, 0.95) = 1.2208 m.
  const BodyDiscs d = body_discs(4.6, 1.9);
  EXPECT_NEAR(d.offset_m, 4.6 / 3, 1e-12);
  EXPECT_NEAR(d.radius_m, 1.2208, 1e-4);
  // Every point of the body (sampled every 5 cm, corners included) lies in one of the three discs.
  double worst = 0.0;
  for (double x = -2.3; x <= 2.3 + 1e-9; x += 0.05)
    for (double y = -0.95; y <= 0.95 + 1e-9; y += 0.05) {
      double nearest = 1e9;
      for (const double c : {-d.offset_m, 0.0, d.offset_m}) nearest = std::min(nearest, std::hypot(x - c, y));
      worst = std::max(worst, nearest);
    }
  EXPECT_LE(worst, d.radius_m + 1e-9);
  EXPECT_GT(worst, d.radius_m - 0.01);  // tight: the corners are on the discs' rims
}

}  // namespace
}  // namespace autocast::planner
