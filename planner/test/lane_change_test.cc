// A route that changes lane on an edge (issue 37: an on-ramp's lane that ends, an exit lane, a turn
// lane): the reference blends from one lane to the other, the planner drives the change on the grid,
// and a car coming up behind in the target lane is given way to, where a car behind in the own lane
// is the follower's business.
#include <gtest/gtest.h>

#include <cmath>

#include "planner/agent.h"
#include "planner/test/fixtures.h"

namespace autocast::planner {
namespace {

using testing::kLaneWidth;
using testing::make_lane;
using testing::make_track;

// One edge "E0", two lanes eastbound: E0_0 at y = -1.6 (right), E0_1 at y = +1.6 (left), x in [0, 400].
RoadNetwork two_lanes_one_way(double length_m = 400.0) {
  RoadNetwork net;
  net.lanes.push_back(make_lane("E0_0", {{0, -kLaneWidth / 2}, {length_m, -kLaneWidth / 2}}));
  net.lanes.push_back(make_lane("E0_1", {{0, kLaneWidth / 2}, {length_m, kLaneWidth / 2}}));
  net.lanes[1].index = 1;
  net.min_xy = {0, -kLaneWidth};
  net.max_xy = {length_m, kLaneWidth};
  return net;
}

TEST(LaneChange, ReferenceBlendsFromOneLaneToTheOther) {
  const RoadNetwork net = two_lanes_one_way();
  const auto ref = ReferencePath::from_lanes(net, {"E0_0", "E0_1"}, 60.0);
  ASSERT_TRUE(ref.ok()) << ref.error().message;
  ASSERT_EQ(ref->lane_changes().size(), 1u);
  const LaneChange& c = ref->lane_changes().front();
  EXPECT_NEAR(c.start_s_m, 0.0, 1e-9);
  EXPECT_NEAR(c.end_s_m, 60.0, 1e-9);
  EXPECT_NEAR(c.offset_m, kLaneWidth, 1e-9);  // to the left
  EXPECT_NEAR(ref->point_at(0).y(), -1.6, 1e-9);
  EXPECT_NEAR(ref->point_at(c.start_s_m + 30).y(), 0.0, 0.05);  // half way across half way along
  EXPECT_NEAR(ref->point_at(100).y(), 1.6, 1e-9);
  EXPECT_NEAR(ref->point_at(ref->length_m()).x(), 400.0, 1e-6);
  // Smooth: the heading never turns more than the steepest point of a 3.2 m smoothstep over 60 m.
  for (double s = 0; s < 120; s += 1) EXPECT_LT(std::abs(ref->heading_at(s)), std::atan(1.5 * kLaneWidth / 60) + 0.01) << s;
  EXPECT_TRUE(ref->changes_lane_within(50, 70));
  EXPECT_FALSE(ref->changes_lane_within(61, 200));
  // Without the second lane: no change.
  EXPECT_TRUE(ReferencePath::from_lanes(net, {"E0_0"})->lane_changes().empty());
  // Three lanes of one edge in a row are not a route.
  const auto three = ReferencePath::from_lanes(net, {"E0_0", "E0_1", "E0_0"});
  ASSERT_FALSE(three.ok());
  EXPECT_NE(three.error().message.find("at most one lane change per edge"), std::string::npos) << three.error().message;
}

struct ChangeRun {
  double min_gap_m = 1e9;     // ego to the other car, boxes
  double final_y_m = 0.0;     // the ego's at the end
  double final_x_m = 0.0;
  double other_x_at_merge_m = 0.0;  // the other car's x when the ego crossed the lane line
  double ego_x_at_merge_m = -1.0;
  bool conflict_seen = false;
  bool kept_lane = false;     // a plan stayed in the old lane to give way
};

// The ego at 15 m/s in the right lane, its route moving into the left one (or staying right), and a
// car in the left lane starting `behind_m` behind it at 22 m/s, tracked every decision interval.
ChangeRun run_change(const std::vector<std::string>& lanes, double behind_m) {
  const RoadNetwork net = two_lanes_one_way();
  VehicleState init;
  init.id = VehicleId{0};
  init.pose = Pose2{30, -1.6, 0};
  init.speed_mps = 15.0;
  AgentParams ap;
  ap.planner.speed.target_speed_mps = 15.0;
  ap.planner.search.allow_oncoming = false;  // as --set ego drives
  ap.planner.predict_along_lanes = true;
  auto agent = Agent::create(net, lanes, init, ap);
  EXPECT_TRUE(agent.ok()) << agent.error().message;
  ChangeRun run;
  for (int tick = 0; tick < 5 * 120; ++tick) {  // 12 s
    const Time now = Time::from_ms(20 * tick);
    const Eigen::Vector2d car(30 - behind_m + 22.0 * now.seconds(), 1.6);
    if (tick % 5 == 0) {
      const auto& plan = agent->plan(now, {make_track(1, car, 4.5, 1.8, 0, {22, 0}, now, 1)}, {});
      run.conflict_seen |= plan.conflict.has_value();
      run.kept_lane |= plan.kept_lane;
    }
    agent->step(Time::from_ms(20));
    const auto& st = agent->state();
    run.min_gap_m = std::min(run.min_gap_m, box_distance({st.pose.position(), 4.5, 1.8, st.pose.heading_rad}, {car, 4.5, 1.8, 0}));
    if (run.ego_x_at_merge_m < 0 && st.pose.y_m > 0) run.ego_x_at_merge_m = st.pose.x_m, run.other_x_at_merge_m = car.x();
    run.final_y_m = st.pose.y_m;
    run.final_x_m = st.pose.x_m;
  }
  return run;
}

TEST(LaneChange, DrivesTheChangeOnAnEmptyRoad) {
  const ChangeRun r = run_change({"E0_0", "E0_1"}, 1000.0);  // the other car far behind, never near
  EXPECT_FALSE(r.conflict_seen);
  EXPECT_FALSE(r.kept_lane);
  EXPECT_NEAR(r.final_y_m, 1.6, 0.3);  // in the left lane
  EXPECT_GT(r.final_x_m, 180.0);       // at speed: 12 s at 15 m/s from x = 30
  EXPECT_GT(r.ego_x_at_merge_m, 30.0);
  EXPECT_LT(r.ego_x_at_merge_m, 120.0);  // across within the change's 60 m (4 s at 15 m/s) and the plan's reach
}

TEST(LaneChange, GivesWayToTheTargetLanesTrafficComingUpBehind) {
  // The other car 8 m behind, 7 m/s faster: cutting in would put the ego right in front of it.
  const ChangeRun r = run_change({"E0_0", "E0_1"}, 8.0);
  EXPECT_TRUE(r.kept_lane);  // drove on in its lane (braking while it steered across put it beside the car)
  EXPECT_GT(r.min_gap_m, 1.0);  // never close beside or in front of it
  EXPECT_NEAR(r.final_y_m, 1.6, 0.3);  // changed after all...
  ASSERT_GT(r.ego_x_at_merge_m, 0.0);
  EXPECT_LT(r.ego_x_at_merge_m, r.other_x_at_merge_m - 4.5);  // ...behind it
}

TEST(LaneChange, WithoutALaneChangeACarComingUpBehindIsTheFollowersBusiness) {
  // The same car in the other lane while the ego keeps its lane: ignored, as before.
  const ChangeRun r = run_change({"E0_0"}, 8.0);
  EXPECT_FALSE(r.conflict_seen);
  EXPECT_FALSE(r.kept_lane);
  EXPECT_NEAR(r.final_y_m, -1.6, 0.3);
}

}  // namespace
}  // namespace autocast::planner
