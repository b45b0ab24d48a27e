// The oracle stage (sim/oracle.h): every relevant object of every other vehicle lands in the
// receiver's inbox at once, nothing irrelevant and nothing of itself. No SUMO, no scene.
#include "sim/oracle.h"

#include <gtest/gtest.h>

#include "planner/test/fixtures.h"
#include "sim/test/stage_fixtures.h"

namespace autocast::sim {
namespace {

using planner::testing::make_track;
using testing::actor_fleet;
using testing::slot;
using testing::update;
using testing::vehicle;
using testing::world_of;

const Time kNow = Time::from_seconds(3);

Trajectory east_from(double x, double y) {  // 10 m/s along +x, waypoints every second for 8 s
  Trajectory t;
  for (int k = 0; k <= 8; ++k) t.waypoints.push_back({{x + 10.0 * k, y, 0}, kNow + Time::from_seconds(k), 10.0});
  return t;
}

// Slot 0 (the ego) and slot 2 drive east along y = 0; slot 1 tracks an oncoming car on that road, a
// parked car far off it, and the ego itself.
struct Layout {
  Fleet fleet = actor_fleet(3);
  Layout() {
    update(fleet, world_of(kNow, {vehicle(0, Role::kEgo, 0, 0, 0, 10), vehicle(1, Role::kOccluder, 30, 8),
                                  vehicle(2, Role::kOccluder, -10, 0, 0, 10)}));
    fleet[slot(1)].tracks = {make_track(1, {60, 0}, 4.6, 1.9, kPi, {-10, 0}, kNow, /*truth=*/7),
                             make_track(2, {0, 300}, 4.6, 1.9, 0, {0, 0}, kNow, /*truth=*/8),
                             make_track(3, {0, 0}, 4.6, 1.9, 0, {10, 0}, kNow, /*truth=*/0)};
    fleet[slot(1)].captured = kNow - Time::from_ms(40);
  }
  Trajectory route(SensorSlot s) const { return east_from(fleet[s].state.pose.x_m, 0); }
};

TEST(Oracle, TheEgoGetsEveryRelevantObjectButItself) {
  Layout l;
  const Oracle oracle(OracleConfig{});
  oracle.deliver(l.fleet, slot(0), kNow, [&l](SensorSlot s) { return l.route(s); });
  const auto& inbox = l.fleet[slot(0)].inbox;
  ASSERT_EQ(inbox.size(), 1u);
  ASSERT_TRUE(inbox.contains({1, 1}));
  EXPECT_EQ(inbox.at({1, 1}).sender, VehicleId{1});
  EXPECT_EQ(inbox.at({1, 1}).capture_time, kNow - Time::from_ms(40));
  EXPECT_TRUE(l.fleet[slot(2)].inbox.empty());  // only the ego receives in a built-in scenario
}

TEST(Oracle, OnASumoConfigurationEveryPresentVehicleReceives) {
  Layout l;
  const Oracle oracle(OracleConfig{{}, /*every_vehicle=*/true});
  oracle.deliver(l.fleet, slot(0), kNow, [&l](SensorSlot s) { return l.route(s); });
  EXPECT_EQ(l.fleet[slot(0)].inbox.size(), 1u);
  EXPECT_TRUE(l.fleet[slot(2)].inbox.contains({1, 1}));
  EXPECT_TRUE(l.fleet[slot(1)].inbox.empty());  // the others track nothing
}

}  // namespace
}  // namespace autocast::sim
