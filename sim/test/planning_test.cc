// Fusion and planning input: the inbox's lifetime, received objects as shared tracks, their ground
// truth from the sender's current track, and collider_seen.
#include <gtest/gtest.h>

#include "perception/fusion.h"
#include "planner/test/fixtures.h"
#include "sim/planning.h"
#include "sim/test/stage_fixtures.h"

namespace autocast::sim {
namespace {

using planner::testing::make_track;
using testing::actor_fleet;
using testing::update;
using testing::vehicle;
using testing::world_of;

using testing::slot;

// A track of sender-seen points around (x, y): a 4 x 2 m patch, 0.5 m up.
perception::Track seen_at(int id, double x, double y, int truth, Time t) {
  perception::Track tr = make_track(id, {x, y}, 4.0, 2.0, 0, {3, 0}, t, truth);
  for (double dx : {-2.0, 0.0, 2.0})
    for (double dy : {-1.0, 1.0}) tr.points_world.emplace_back(static_cast<float>(x + dx), static_cast<float>(y + dy), 0.5f);
  return tr;
}

// Self (slot 0) at the origin with one own track at (10, 0); sender (slot 1) 40 m east.
struct Layout {
  Fleet fleet = actor_fleet(2);
  Time now = Time::from_seconds(3);
  Layout() {
    update(fleet, world_of(now, {vehicle(0, Role::kEgo, 0, 0), vehicle(1, Role::kOccluder, 40, 0)}));
    fleet[slot(0)].sensor_pose = make_pose3(0, 0, 1.8, 0);
    fleet[slot(0)].tracks = {seen_at(1, 10, 0, /*truth=*/4, now)};
    fleet[slot(1)].sensor_pose = make_pose3(40, 0, 1.8, kPi);
  }
  void receive(int sender_slot, const perception::Track& tr, Time captured) {
    const FleetVehicle& s = fleet[slot(sender_slot)];
    fleet[slot(0)].inbox[{sender_slot, tr.id.value}] = perception::make_shared(tr, s.id, s.sensor_pose, captured);
  }
};

TEST(FusedInput, ReceivedObjectsBecomeSharedTracksWithAgeAndTheSendersTruth) {
  Layout l;
  const perception::Track collider = seen_at(7, 30, 10, /*truth=*/9, l.now);
  l.fleet[slot(1)].tracks = {collider};
  l.receive(1, collider, l.now - Time::from_ms(30));
  const PlannerInput in = fused_input(l.fleet[slot(0)], l.fleet, l.now, Time::from_ms(500), {});
  ASSERT_EQ(in.tracks.size(), 2u);
  EXPECT_FALSE(in.tracks[0].shared);  // own first
  EXPECT_EQ(in.tracks[0].id, TrackId{1});
  const perception::Track& s = in.tracks[1];
  EXPECT_TRUE(s.shared);
  EXPECT_EQ(s.sender, VehicleId{1});
  EXPECT_EQ(s.age, Time::from_ms(30));
  EXPECT_EQ(s.truth_vehicle, VehicleId{9});
  EXPECT_EQ(s.id, TrackId{2'000'007});  // 1'000'000 * (sender + 1) + source id
  EXPECT_NEAR(s.box.center.x(), 30.0, 1e-4);  // back in the map frame
  EXPECT_NEAR(s.box.center.y(), 10.0, 1e-4);
  EXPECT_EQ(in.shared, 1);
  EXPECT_NEAR(in.staleness_ms_sum, 30.0, 1e-9);
}

TEST(FusedInput, DropsObjectsOlderThanTheLifetime) {
  Layout l;
  const perception::Track fresh = seen_at(7, 30, 10, 9, l.now), stale = seen_at(8, 30, -10, 10, l.now);
  l.fleet[slot(1)].tracks = {fresh, stale};
  l.receive(1, fresh, l.now - Time::from_ms(500));   // exactly the lifetime: kept
  l.receive(1, stale, l.now - Time::from_ms(501));   // older: dropped
  const PlannerInput in = fused_input(l.fleet[slot(0)], l.fleet, l.now, Time::from_ms(500), {});
  EXPECT_EQ(l.fleet[slot(0)].inbox.size(), 1u);
  EXPECT_TRUE(l.fleet[slot(0)].inbox.contains({1, 7}));
  ASSERT_EQ(in.tracks.size(), 2u);
  EXPECT_EQ(in.tracks[1].truth_vehicle, VehicleId{9});
  EXPECT_EQ(in.tracks[1].age, Time::from_ms(500));
  EXPECT_EQ(in.shared, 1);
  EXPECT_NEAR(in.staleness_ms_sum, 500.0, 1e-9);
}

TEST(FusedInput, TruthOnlyFromTheSendersCurrentTrackWithThatSourceId) {
  Layout l;
  const perception::Track gone = seen_at(7, 30, 10, 9, l.now);
  l.fleet[slot(1)].tracks = {seen_at(8, 30, 10, 12, l.now)};  // the sender no longer has track 7
  l.receive(1, gone, l.now - Time::from_ms(50));
  const PlannerInput in = fused_input(l.fleet[slot(0)], l.fleet, l.now, Time::from_ms(500), {});
  ASSERT_EQ(in.tracks.size(), 2u);
  EXPECT_TRUE(in.tracks[1].shared);
  EXPECT_FALSE(in.tracks[1].truth_vehicle.valid());
}

TEST(FusedInput, DuplicateOfAnOwnTrackIsNotHandedOn) {
  Layout l;
  const perception::Track same = seen_at(7, 10.5, 0, 4, l.now);  // 0.5 m from the own track at (10, 0)
  l.fleet[slot(1)].tracks = {same};
  l.receive(1, same, l.now - Time::from_ms(20));
  const PlannerInput in = fused_input(l.fleet[slot(0)], l.fleet, l.now, Time::from_ms(500), perception::FusionConfig{1.5});
  ASSERT_EQ(in.tracks.size(), 1u);
  EXPECT_EQ(in.shared, 0);
  EXPECT_EQ(in.staleness_ms_sum, 0.0);
  EXPECT_EQ(l.fleet[slot(0)].inbox.size(), 1u);  // still in the inbox, just not fused
}

TEST(OwnInput, OwnTracksOnly) {
  Layout l;
  l.receive(1, seen_at(7, 30, 10, 9, l.now), l.now);
  const PlannerInput in = own_input(l.fleet[slot(0)]);
  ASSERT_EQ(in.tracks.size(), 1u);
  EXPECT_EQ(in.tracks[0].id, TrackId{1});
  EXPECT_EQ(in.shared, 0);
}

TEST(ColliderSeen, OwnAndSharedReportedApart) {
  const Time t{};
  PlannerInput in;
  in.tracks = {make_track(1, {0, 0}, 4, 2, 0, {0, 0}, t, 3), make_track(2, {5, 0}, 4, 2, 0, {0, 0}, t, 9, /*shared=*/true)};
  EXPECT_EQ(collider_seen(in, VehicleId{3}).own, true);
  EXPECT_EQ(collider_seen(in, VehicleId{3}).shared, false);
  EXPECT_EQ(collider_seen(in, VehicleId{9}).own, false);
  EXPECT_EQ(collider_seen(in, VehicleId{9}).shared, true);
  EXPECT_FALSE(collider_seen(in, VehicleId{4}).own || collider_seen(in, VehicleId{4}).shared);
  in.tracks.push_back(make_track(3, {8, 0}, 4, 2, 0, {0, 0}, t, 9));
  EXPECT_TRUE(collider_seen(in, VehicleId{9}).own && collider_seen(in, VehicleId{9}).shared);
  // No collider (an invalid id) is never seen, even by tracks without ground truth.
  in.tracks.push_back(make_track(4, {12, 0}, 4, 2, 0, {0, 0}, t));
  EXPECT_FALSE(collider_seen(in, VehicleId{}).own || collider_seen(in, VehicleId{}).shared);
}

}  // namespace
}  // namespace autocast::sim
