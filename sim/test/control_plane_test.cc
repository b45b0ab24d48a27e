// The control plane: intended trajectories, the trajectory exchange, and object maps with
// y = (1 - v) r per receiver.
#include <gtest/gtest.h>

#include "planner/test/fixtures.h"
#include "sim/control_plane.h"
#include "sim/test/stage_fixtures.h"

namespace autocast::sim {
namespace {

using planner::testing::make_track;
using testing::actor_fleet;
using testing::update;
using testing::vehicle;
using testing::world_of;

using testing::slot;

Trajectory held_at(Pose2 p, Time from, Time to) {
  Trajectory t;
  t.waypoints = {Waypoint{p, from, 0.0}, Waypoint{p, to, 0.0}};
  return t;
}

TEST(IntendedTrajectory, ParkedHoldsItsPoseForParkedTrajectoryS) {
  Fleet f = actor_fleet(1);
  update(f, world_of(Time::from_ms(500), {vehicle(0, Role::kOccluder, 3, 4, 0.5, 0.0), vehicle(2, Role::kBackground, 7, 8, 1.0, 0.0)}));
  ControlPlaneConfig cfg;
  cfg.parked_trajectory_s = 2.5;
  const Time now = Time::from_ms(500);
  for (int s : {0, 1}) {  // a parked actor, a stopped background vehicle
    const FleetVehicle& v = f[slot(s)];
    const Trajectory t = intended_trajectory(v, nullptr, now, cfg);
    ASSERT_EQ(t.waypoints.size(), 2u);
    EXPECT_EQ(t.waypoints[0].pose, v.state.pose);
    EXPECT_EQ(t.waypoints[1].pose, v.state.pose);
    EXPECT_EQ(t.waypoints[0].time, now);
    EXPECT_EQ(t.waypoints[1].time, now + Time::from_ms(2500));
    EXPECT_EQ(t.waypoints[1].speed_mps, 0.0);
  }
}

TEST(IntendedTrajectory, MovingBackgroundGoesStraightAheadOverTheHorizon) {
  Fleet f = actor_fleet(1);
  const double heading = kPi / 2;  // north
  update(f, world_of(Time::from_seconds(1), {vehicle(0, Role::kEgo, 0, 0), vehicle(2, Role::kBackground, 10, -5, heading, 8.0)}));
  ControlPlaneConfig cfg;
  cfg.relevance.horizon_s = 4.0;
  const Time now = Time::from_seconds(1);
  const Trajectory t = intended_trajectory(f[slot(1)], nullptr, now, cfg);
  ASSERT_EQ(t.waypoints.size(), 2u);
  EXPECT_EQ(t.waypoints[0].time, now);
  EXPECT_EQ(t.waypoints[1].time, now + Time::from_seconds(4));
  EXPECT_NEAR(t.waypoints[1].pose.x_m, 10.0, 1e-9);
  EXPECT_NEAR(t.waypoints[1].pose.y_m, -5.0 + 8.0 * 4.0, 1e-9);
  EXPECT_DOUBLE_EQ(t.waypoints[1].pose.heading_rad, heading);
  EXPECT_DOUBLE_EQ(t.waypoints[0].speed_mps, 8.0);
  EXPECT_DOUBLE_EQ(t.waypoints[1].speed_mps, 8.0);
  // Half way, at its speed.
  EXPECT_NEAR(t.at(now + Time::from_seconds(2)).y_m, -5.0 + 16.0, 1e-9);
}

TEST(IntendedTrajectory, NominalPlanIsUsedWhenGiven) {
  Fleet f = actor_fleet(1);
  update(f, world_of(Time{}, {vehicle(0, Role::kEgo, 0, 0, 0, 5.0)}));
  ControlPlaneConfig cfg;
  Trajectory nominal;
  nominal.waypoints = {Waypoint{Pose2{0, 0, 0}, Time{}, 5.0}, Waypoint{Pose2{5, 1, 0.2}, Time::from_seconds(1), 5.0},
                       Waypoint{Pose2{9, 3, 0.4}, Time::from_seconds(2), 4.0}};
  EXPECT_EQ(intended_trajectory(f[slot(0)], &nominal, Time{}, cfg), nominal);
  // An empty nominal falls back to the held pose (an actor without a plan is parked).
  const Trajectory empty;
  const Trajectory fallback = intended_trajectory(f[slot(0)], &empty, Time{}, cfg);
  EXPECT_EQ(fallback, held_at(Pose2{0, 0, 0}, Time{}, Time::from_seconds(cfg.parked_trajectory_s)));
}

TEST(ExchangeTrajectories, ChanceOneHearsAllChanceZeroKeepsTheLast) {
  Fleet f = actor_fleet(2);
  update(f, world_of(Time{}, {vehicle(0, Role::kEgo, 0, 0), vehicle(1, Role::kCollider, 10, 0),
                              vehicle(2, Role::kBackground, 20, 0)}));
  RngStream rng(5);
  std::vector<Trajectory> first(3), second(3);
  for (int s = 0; s < 3; ++s) {
    first[static_cast<std::size_t>(s)] = held_at(Pose2{1.0 * s, 0, 0}, Time{}, Time::from_seconds(1));
    second[static_cast<std::size_t>(s)] = held_at(Pose2{1.0 * s, 9, 0}, Time::from_ms(100), Time::from_seconds(1));
  }
  exchange_trajectories(f, first, [](SensorSlot, SensorSlot) { return 1.0; }, rng);
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j) {
      if (i == j) {
        EXPECT_FALSE(f.vehicles()[i].heard[j].has_value());  // nobody hears itself
        continue;
      }
      ASSERT_TRUE(f.vehicles()[i].heard[j].has_value());
      EXPECT_EQ(*f.vehicles()[i].heard[j], first[j]);
    }
  exchange_trajectories(f, second, [](SensorSlot, SensorSlot) { return 0.0; }, rng);
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j)
      if (i != j) {
        EXPECT_EQ(*f.vehicles()[i].heard[j], first[j]);  // the last heard stays
      }
}

TEST(ExchangeTrajectories, ChanceIsFromSenderToReceiverAndAbsentVehiclesTakeNoPart) {
  Fleet f = actor_fleet(3);
  update(f, world_of(Time{}, {vehicle(0, Role::kEgo, 0, 0), vehicle(1, Role::kCollider, 10, 0)}));  // actor 2 absent
  RngStream rng(5);
  std::vector<Trajectory> b(3);
  for (int s = 0; s < 3; ++s) b[static_cast<std::size_t>(s)] = held_at(Pose2{1.0 * s, 0, 0}, Time{}, Time::from_seconds(1));
  int calls = 0;
  // Only 0 -> 1 gets through.
  exchange_trajectories(f, b, [&](SensorSlot from, SensorSlot to) {
    ++calls;
    return from == slot(0) && to == slot(1) ? 1.0 : 0.0;
  }, rng);
  EXPECT_EQ(calls, 2);  // 0 <-> 1 only; slot 2 is absent
  EXPECT_TRUE(f[slot(1)].heard[0].has_value());
  EXPECT_FALSE(f[slot(0)].heard[1].has_value());
  EXPECT_FALSE(f[slot(0)].heard[2].has_value());
  EXPECT_FALSE(f[slot(2)].heard[0].has_value());
}

// The object-map layout: receiver j (slot 1) parked at the origin facing east, sensor 1.8 m up; an
// object k 30 m east driving west at 10 m/s (it reaches j in ~2.5 s); sender i (slot 0) 10 m north
// knows k and optionally a 10 m x 2.5 m, 3.5 m tall truck between them (x = 15).
struct ObjectMapLayout {
  Fleet fleet = actor_fleet(2);
  ControlPlaneConfig cfg;
  Time now = Time::from_seconds(2);

  explicit ObjectMapLayout(bool truck_between) {
    update(fleet, world_of(now, {vehicle(0, Role::kOccluder, 15, 10), vehicle(1, Role::kEgo, 0, 0)}));
    FleetVehicle& i = fleet[slot(0)];
    FleetVehicle& j = fleet[slot(1)];
    i.sensor_pose = make_pose3(15, 10, 1.8, 0);
    j.sensor_pose = make_pose3(0, 0, 1.8, 0);
    perception::Track k = make_track(7, {30, 0}, 4.5, 1.8, kPi, {-10, 0}, now, /*truth=*/9);
    k.payload_bytes = 4800;
    perception::Track truck = make_track(8, truck_between ? Eigen::Vector2d(15, 0) : Eigen::Vector2d(15, -30), 10.0, 2.5, 0,
                                         {0, 0}, now, /*truth=*/10);
    truck.points_world = {Eigen::Vector3f(12, 0, 0.3f), Eigen::Vector3f(18, 0, 3.5f)};
    truck.payload_bytes = 48;
    perception::Track self_of_j = make_track(9, {0, 0}, 4.5, 1.8, 0, {0, 0}, now, /*truth=*/1);  // i sees j
    i.tracks = {k, truck, self_of_j};
    i.heard[1] = held_at(j.state.pose, now, now + Time::from_seconds(5));
  }
};

TEST(ObjectMap, HiddenObjectOnACollisionCourseIsWorthOneToTheReceiver) {
  ObjectMapLayout l(/*truck_between=*/true);
  const auto map = object_map(l.fleet, slot(0), l.now, l.cfg);
  ASSERT_EQ(map.size(), 3u);  // every track, in order
  EXPECT_EQ(map[0].track, 7);
  EXPECT_EQ(map[0].bytes, 4800);
  ASSERT_EQ(map[0].rewards.size(), 1u);
  EXPECT_EQ(map[0].rewards[0].first, slot(1));
  EXPECT_DOUBLE_EQ(map[0].rewards[0].second, 1.0);
  EXPECT_EQ(map[1].track, 8);
  EXPECT_TRUE(map[1].rewards.empty());  // the parked truck cannot collide with parked j
  EXPECT_EQ(map[2].track, 9);
  EXPECT_TRUE(map[2].rewards.empty());  // j's own track (truth_vehicle == j): nothing for j
}

TEST(ObjectMap, SameObjectInClearViewIsWorthNothing) {
  ObjectMapLayout l(/*truck_between=*/false);
  const auto map = object_map(l.fleet, slot(0), l.now, l.cfg);
  ASSERT_EQ(map.size(), 3u);
  EXPECT_TRUE(map[0].rewards.empty());
}

TEST(ObjectMap, OutOfRangeCountsAsHiddenMovingAwayOrUnheardCountsNothing) {
  {  // j's LiDAR range short of k: not visible, so hidden and relevant -> reward
    ObjectMapLayout l(/*truck_between=*/false);
    l.cfg.lidar_range_m = 20.0;
    EXPECT_EQ(object_map(l.fleet, slot(0), l.now, l.cfg)[0].rewards.size(), 1u);
  }
  {  // k driving away from j: hidden but not relevant
    ObjectMapLayout l(/*truck_between=*/true);
    l.fleet[slot(0)].tracks[0].velocity_mps = {10, 0};
    EXPECT_TRUE(object_map(l.fleet, slot(0), l.now, l.cfg)[0].rewards.empty());
  }
  {  // i never heard j's trajectory: j is no receiver
    ObjectMapLayout l(/*truck_between=*/true);
    l.fleet[slot(0)].heard[1].reset();
    EXPECT_TRUE(object_map(l.fleet, slot(0), l.now, l.cfg)[0].rewards.empty());
  }
}

TEST(ObjectMap, ReceiverSeesOverACarHeightOccluderFromItsSensorHeight) {
  // The truck without points is only 1.5 m tall to i: j's sensor at 1.8 m sees k over it.
  ObjectMapLayout l(/*truck_between=*/true);
  l.fleet[slot(0)].tracks[1].points_world.clear();
  EXPECT_TRUE(object_map(l.fleet, slot(0), l.now, l.cfg)[0].rewards.empty());
  // j's height comes from its state, not its latest frame: before j's first frame (identity pose,
  // z = 0, as for a vehicle that joined between its LiDAR's frames) k is still seen over the truck.
  l.fleet[slot(1)].sensor_pose = Eigen::Isometry3d::Identity();
  EXPECT_TRUE(object_map(l.fleet, slot(0), l.now, l.cfg)[0].rewards.empty());
}

TEST(ControlPlane, OneMessagePerPresentVehicleInSlotOrder) {
  ObjectMapLayout l(/*truck_between=*/true);
  l.fleet[slot(0)].heard[1].reset();  // the exchange below restores it
  std::vector<Trajectory> broadcast = {held_at(l.fleet[slot(0)].state.pose, l.now, l.now + Time::from_seconds(5)),
                                       held_at(l.fleet[slot(1)].state.pose, l.now, l.now + Time::from_seconds(5))};
  RngStream rng(3);
  const auto msgs = control_plane(l.fleet, broadcast, l.now, l.cfg, [](SensorSlot, SensorSlot) { return 1.0; }, rng);
  ASSERT_EQ(msgs.size(), 2u);
  EXPECT_EQ(msgs[0].sender, slot(0));
  EXPECT_EQ(msgs[1].sender, slot(1));
  EXPECT_EQ(msgs[0].trajectory, broadcast[0]);
  ASSERT_EQ(msgs[0].objects.size(), 3u);
  ASSERT_EQ(msgs[0].objects[0].rewards.size(), 1u);
  EXPECT_EQ(msgs[0].objects[0].rewards[0].first, slot(1));
  EXPECT_TRUE(msgs[1].objects.empty());  // j has no tracks
}

TEST(ControlPlane, OnlyVehiclesInSchedulerReachGetMapsAndRewards) {
  ObjectMapLayout l(/*truck_between=*/true);
  std::vector<Trajectory> broadcast = {held_at(l.fleet[slot(0)].state.pose, l.now, l.now + Time::from_seconds(5)),
                                       held_at(l.fleet[slot(1)].state.pose, l.now, l.now + Time::from_seconds(5))};
  const auto run = [&](std::vector<bool> in_reach) {
    RngStream rng(3);
    return control_plane(l.fleet, broadcast, l.now, l.cfg, [](SensorSlot, SensorSlot) { return 1.0; }, rng, nullptr, in_reach);
  };
  const auto all = run({});
  EXPECT_EQ(run({true, true}), all);  // everyone in reach: the full maps
  {  // receiver j out of reach: i still lists its tracks, with no reward to j
    const auto msgs = run({true, false});
    ASSERT_EQ(msgs.size(), 2u);
    ASSERT_EQ(msgs[0].objects.size(), 3u);
    for (const auto& e : msgs[0].objects) EXPECT_TRUE(e.rewards.empty()) << e.track;
  }
  {  // sender i out of reach: it still broadcasts its trajectory, with an empty map
    const auto msgs = run({false, true});
    ASSERT_EQ(msgs.size(), 2u);
    EXPECT_EQ(msgs[0].sender, slot(0));
    EXPECT_EQ(msgs[0].trajectory, broadcast[0]);
    EXPECT_TRUE(msgs[0].objects.empty());
  }
}

}  // namespace
}  // namespace autocast::sim
