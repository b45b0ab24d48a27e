#include "planner/path_search.h"

#include <gtest/gtest.h>

#include "planner/test/fixtures.h"

namespace autocast::planner {
namespace {

using testing::make_track;
using testing::two_lane_road;

struct Road {
  DrivableGrid grid;
  ReferencePath ref;
  RouteField field;
};

Road make_road(const std::vector<perception::Track>& objects) {
  const RoadNetwork net = two_lane_road(200);
  Road r{*DrivableGrid::from_network(net, {-5, -10}, {205, 10}, 0.5), *ReferencePath::from_lanes(net, {"E0_0"}), {}};
  r.field = RouteField(r.grid, r.ref);
  r.grid.block_tracks(objects, Time{}, ObstacleParams{});
  return r;
}

// Checks every invariant the search promises: free drivable cells only, curvature within the limit
// (measured from consecutive sampled headings), and reports how far into the oncoming lane it went.
void check_path(const Road& r, const PathResult& res, double kmax) {
  ASSERT_GE(res.points.size(), 2u);
  for (std::size_t i = 0; i < res.points.size(); ++i) {
    const auto& q = res.points[i];
    const int c = r.grid.cell_of(q.pose.position());
    ASSERT_GE(c, 0);
    EXPECT_TRUE(r.grid.drivable(c)) << "point " << i;
    if (q.s_m > SearchParams{}.start_clearance_m) {
      // Centre and the body's front and rear disc centres are never in an occupied (dilated) cell.
      for (const double off : {0.0, 1.35, -1.35}) {
        const int b = r.grid.cell_of(q.pose.position() + off * q.pose.forward());
        EXPECT_TRUE(b < 0 || !r.grid.blocked(b)) << "point " << i << " at " << q.pose.x_m << "," << q.pose.y_m;
      }
    }
    if (i > 0) {
      const auto& p = res.points[i - 1];
      const double ds = q.s_m - p.s_m;
      ASSERT_GT(ds, 0);
      const double k = std::abs(wrap_angle(q.pose.heading_rad - p.pose.heading_rad)) / ds;
      EXPECT_LE(k, kmax + 1e-9) << "point " << i;
      // Consecutive samples are consistent with the headings (no jumps).
      EXPECT_NEAR((q.pose.position() - p.pose.position()).norm(), ds, 1e-3);
    }
  }
}

struct OvertakeCase {
  double speed_mps;
  double start_x;
};

class Overtake : public ::testing::TestWithParam<OvertakeCase> {};

TEST_P(Overtake, AroundParkedTruckThroughOncomingLane) {
  const auto c = GetParam();
  // Truck 12 x 2.5 m parked in the eastbound lane, centre x = 40.
  const Road r = make_road({make_track(1, {40, -1.6}, 12, 2.5, 0, {0, 0}, Time{})});
  SearchParams sp;
  const Pose2 start{c.start_x, -1.6, 0.0};
  const PathResult res = search_path(r.grid, r.field, r.ref, start, c.speed_mps, 80.0, sp);
  ASSERT_TRUE(res.found) << "expansions " << res.expansions;
  EXPECT_TRUE(res.uses_oncoming);
  const double kmax = max_curvature(c.speed_mps, sp);
  EXPECT_NEAR(kmax, std::min(0.2, 3.0 / std::pow(std::max(c.speed_mps, 3.0), 2)), 1e-12);
  check_path(r, res, kmax);
  // Passes the truck on its left (in the oncoming lane) and ends back in the own lane.
  double y_at_truck = -10;
  for (const auto& q : res.points)
    if (std::abs(q.pose.x_m - 40) < 0.3) y_at_truck = std::max(y_at_truck, q.pose.y_m);
  EXPECT_GT(y_at_truck, 0.85);
  EXPECT_NEAR(res.points.back().pose.y_m, -1.6, sp.goal_lateral_tolerance_m + 1e-9);
  EXPECT_GE(res.points.back().pose.x_m, 80.0 - 0.5);
}

INSTANTIATE_TEST_SUITE_P(Speeds, Overtake,
                         ::testing::Values(OvertakeCase{0.0, 22.0}, OvertakeCase{3.0, 20.0}, OvertakeCase{6.0, 5.0},
                                           OvertakeCase{9.0, 0.0}));

// A path round a truck that stands out into the oncoming lane (the overtaking scenario's, 0.8 m)
// keeps the clearance margin where there is room, so it is still free when the truck's box grows a
// little as more of it comes into view (0.3 m back and 0.1 m out): hugging the hard zone at its rear
// corner, the ego's pull-out was closed off by such a change and left it in a dead end.
TEST(PathSearch, APullOutSurvivesASmallChangeOfTheTrucksBox) {
  const RoadNetwork net = two_lane_road(200);
  DrivableGrid grid = *DrivableGrid::from_network(net, {-5, -10}, {205, 10}, 0.5);
  grid.keep_off_road_edge(0.2);  // centres up to y = 3.0, the scenario's road edge less 0.5 m
  const ReferencePath ref = *ReferencePath::from_lanes(net, {"E0_0"});
  const RouteField field(grid, ref);
  const BodyDiscs discs = body_discs(4.6, 1.9);
  ObstacleParams op;
  op.body_radius_m = discs.radius_m;
  SearchParams sp;
  sp.body_offset_m = discs.offset_m;
  // The truck's side at y = 0.3, as in the scenario: the corridor for the centre is y in [1.82, 3.0].
  grid.block_tracks({make_track(1, {40, -0.95}, 10, 2.5, 0, {0, 0}, Time{})}, Time{}, op);
  for (const Pose2 start : {Pose2{20, -1.6, 0}, Pose2{28, -1.6, 0}}) {
    const PathResult res = search_path(grid, field, ref, start, 3.0, 80.0, sp);
    ASSERT_TRUE(res.found);
    DrivableGrid grown = grid;
    grown.clear_obstacles();
    grown.block_tracks({make_track(1, {39.85, -0.9}, 10.3, 2.6, 0, {0, 0}, Time{})}, Time{}, op);
    EXPECT_TRUE(continue_path(grown, res, start, sp).found) << "from x = " << start.x_m;
  }
}

TEST(PathSearch, StaysInOwnLaneWhenFree) {
  const Road r = make_road({});
  const PathResult res = search_path(r.grid, r.field, r.ref, Pose2{10, -1.6, 0}, 10.0, 70.0, SearchParams{});
  ASSERT_TRUE(res.found);
  EXPECT_FALSE(res.uses_oncoming);
  for (const auto& q : res.points) EXPECT_NEAR(q.pose.y_m, -1.6, 0.05);
}

TEST(PathSearch, TooFastToSwerveGivesPartialPathBeforeTheTruck) {
  // At 15 m/s the curvature limit (3 / 225) cannot clear a truck 15 m ahead: no path, and the partial
  // path stops short of the blocked cells.
  const Road r = make_road({make_track(1, {40, -1.6}, 12, 2.5, 0, {0, 0}, Time{})});
  SearchParams sp;
  const PathResult res = search_path(r.grid, r.field, r.ref, Pose2{19, -1.6, 0}, 15.0, 80.0, sp);
  EXPECT_FALSE(res.found);
  check_path(r, res, max_curvature(15.0, sp));
  EXPECT_LT(res.points.back().pose.x_m, 40 - 6 - 0.9);
}

TEST(PathSearch, BothLanesBlockedNoPath) {
  const Road r = make_road({make_track(1, {40, -1.6}, 12, 2.5, 0, {0, 0}, Time{}),
                            make_track(2, {40, 1.6}, 4.5, 1.8, kPi, {0, 0}, Time{})});
  SearchParams sp;
  const PathResult res = search_path(r.grid, r.field, r.ref, Pose2{10, -1.6, 0}, 0.0, 80.0, sp);
  EXPECT_FALSE(res.found);
  check_path(r, res, max_curvature(0.0, sp));
  // Short of both blocked zones (truck from 33.1 m, oncoming car from 36.85 m).
  EXPECT_LT(res.points.back().pose.x_m, 40 - 2.25 - 0.9);
}

TEST(PathSearch, Deterministic) {
  const Road r = make_road({make_track(1, {40, -1.6}, 12, 2.5, 0, {0, 0}, Time{})});
  const auto a = search_path(r.grid, r.field, r.ref, Pose2{20, -1.6, 0}, 2.0, 80.0, SearchParams{});
  const auto b = search_path(r.grid, r.field, r.ref, Pose2{20, -1.6, 0}, 2.0, 80.0, SearchParams{});
  EXPECT_EQ(a, b);
}

// A path found around a parked truck is kept from a pose on it (s re-based at the nearest sample),
// refused from a pose off it (0.8 m aside, or 20 degrees turned) and once a sample is blocked.
TEST(ContinuePath, KeepsTheEarlierPathWhileTheVehicleIsOnItAndItIsFree) {
  const perception::Track truck = make_track(1, {60, -1.6}, 10, 2.5, 0, {0, 0}, Time{});
  Road r = make_road({truck});
  const PathResult first = search_path(r.grid, r.field, r.ref, Pose2{40, -1.6, 0}, 5.0, 90.0, SearchParams{});
  ASSERT_TRUE(first.found);
  const PathPoint& mid = first.points[first.points.size() / 3];
  const PathResult kept = continue_path(r.grid, first, mid.pose, SearchParams{});
  ASSERT_TRUE(kept.found);
  EXPECT_NEAR(kept.points.front().s_m, 0.0, 1e-9);
  EXPECT_EQ(kept.points.back().pose, first.points.back().pose);
  EXPECT_NEAR(kept.points.back().s_m, first.points.back().s_m - mid.s_m, 1e-9);
  check_path(r, kept, 1.0);
  const Eigen::Vector2d aside = mid.pose.position() + 0.8 * Eigen::Vector2d(-std::sin(mid.pose.heading_rad), std::cos(mid.pose.heading_rad));
  EXPECT_FALSE(continue_path(r.grid, first, Pose2{aside.x(), aside.y(), mid.pose.heading_rad}, SearchParams{}).found);
  EXPECT_FALSE(continue_path(r.grid, first, Pose2{mid.pose.x_m, mid.pose.y_m, mid.pose.heading_rad + 0.35}, SearchParams{}).found);
  // A second parked car on the path ahead: the earlier path is no longer free.
  Road blocked = make_road({truck, make_track(2, first.points[first.points.size() * 2 / 3].pose.position(), 4.5, 1.8, 0, {0, 0}, Time{})});
  EXPECT_FALSE(continue_path(blocked.grid, first, mid.pose, SearchParams{}).found);
  EXPECT_FALSE(continue_path(r.grid, PathResult{}, mid.pose, SearchParams{}).found);
}

}  // namespace
}  // namespace autocast::planner
