// The collective-perception figures stage (sim/cp_figures.h) on a hand-made fleet: awareness from own
// tracks, received objects and heard control messages; one sample per present vehicle and interval.
#include "sim/cp_figures.h"

#include <gtest/gtest.h>

#include "perception/fusion.h"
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

TEST(CpFigures, ThresholdsFollowTheRunsOutcomeAndMac) {
  scenarios::RunConfig c;
  c.outcome.ttc_s = 2.5;
  c.radio.mac = "csma";
  EXPECT_EQ(CpFigures::metrics_config(c).cbr_threshold_dbm, -85.0);
  EXPECT_EQ(CpFigures::metrics_config(c).ttc_conflict_s, 2.5);
  c.radio.mac = "sps";
  EXPECT_EQ(CpFigures::metrics_config(c).cbr_threshold_dbm, -94.0);
}

// Two equipped vehicles and an unequipped one (id 5), all within 100 m of each other. Slot 0 tracks
// vehicle 5 itself; slot 1 knows it only from slot 0's shared object, and slot 0 from slot 1's
// control message.
TEST(CpFigures, AwarenessCountsOwnTracksReceivedObjectsAndHeardMessages) {
  const Time now = Time::from_seconds(1);
  Fleet fleet = actor_fleet(2);
  fleet.set_equip_policy(EquipPolicy{0.0, {}});
  const WorldSnapshot world =
      world_of(now, {vehicle(0, Role::kEgo, 0, 0), vehicle(1, Role::kOccluder, 30, 0), vehicle(5, Role::kBackground, 50, 0)});
  update(fleet, world);
  ASSERT_EQ(fleet.size(), 2u);
  const perception::Track five = make_track(9, {50, 0}, 4.6, 1.9, 0, {0, 0}, now, /*truth=*/5);
  fleet[slot(0)].tracks = {five};
  fleet[slot(1)].inbox[{0, 9}] = perception::make_shared(five, VehicleId{0}, Eigen::Isometry3d::Identity(), now);
  Trajectory msg;
  msg.waypoints.push_back({{30, 0, 0}, now - Time::from_ms(200), 0.0});
  fleet[slot(0)].heard.assign(2, std::nullopt);
  fleet[slot(0)].heard[1] = msg;

  scenarios::RunConfig c;
  c.equip.awareness_radius_m = 100;
  CpFigures figures(c);
  figures.observe_interval(fleet, world, Time::from_ms(500));
  results::RunResult r;
  figures.fill(r);
  ASSERT_TRUE(r.awareness_ratio);
  EXPECT_EQ(r.awareness_ratio->samples, 2);
  // Slot 0: of {1, 5} it tracks 5 and heard 1; slot 1: of {0, 5} it tracks none and received 5.
  EXPECT_DOUBLE_EQ(r.awareness_ratio->own, (0.5 + 0.0) / 2);
  EXPECT_DOUBLE_EQ(r.awareness_ratio->combined, (1.0 + 0.5) / 2);
  ASSERT_TRUE(r.collective_perception);
  EXPECT_NEAR(r.collective_perception->vehicle_seconds, 0.2, 1e-12);  // 2 vehicles x 100 ms

  // A message older than the lifetime no longer counts.
  CpFigures later(c);
  later.observe_interval(fleet, world, Time::from_ms(100));
  results::RunResult r2;
  later.fill(r2);
  EXPECT_DOUBLE_EQ(r2.awareness_ratio->combined, (0.5 + 0.5) / 2);
}

TEST(CpFigures, NoSampleNoFigures) {
  CpFigures figures{scenarios::RunConfig{}};
  results::RunResult r;
  figures.fill(r);
  EXPECT_FALSE(r.awareness_ratio);
  EXPECT_FALSE(r.collective_perception);
}

}  // namespace
}  // namespace autocast::sim
