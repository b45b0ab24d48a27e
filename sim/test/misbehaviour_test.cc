// The misbehaviour stage (sim/misbehaviour.h) on a hand-made fleet: who attacks, what an attacker
// advertises in its control message and sends, and the defence's counts. No SUMO, no scene.
#include "sim/misbehaviour.h"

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

ScenarioPlan plan_of(std::vector<std::pair<std::string, Role>> actors) {
  ScenarioPlan p;
  for (auto& [id, role] : actors) {
    ActorPlan a;
    a.id = id;
    a.role = role;
    p.actors.push_back(std::move(a));
  }
  return p;
}

scenarios::RunConfig attack(scenarios::AttackKind kind, std::vector<std::string> senders) {
  scenarios::RunConfig c;
  c.attack.kind = kind;
  c.attack.senders = std::move(senders);
  return c;
}

const ScenarioPlan kPlan = plan_of({{"ego", Role::kEgo}, {"truck", Role::kOccluder}, {"car", Role::kCollider}, {"van", Role::kOccluder}});

TEST(Misbehaviour, SendersAreActorsOrRolesNeverTheEgo) {
  Misbehaviour m(attack(scenarios::AttackKind::kShift, {"role:occluder"}));
  ASSERT_TRUE(m.set_senders(kPlan, "s.toml").ok());
  EXPECT_EQ(m.state().attacker_actors, (std::vector<SensorSlot>{slot(1), slot(3)}));

  Misbehaviour ego(attack(scenarios::AttackKind::kShift, {"ego"}));
  const Status st = ego.set_senders(kPlan, "s.toml");
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().message,
            "s.toml: attack.sender = 'ego': no such actor (the ego cannot be one); actors: truck, car, van; or role:occluder, role:collider");
}

TEST(Misbehaviour, JoinMarksNamedActorsAndDrawsBackgroundVehicles) {
  Fleet fleet = actor_fleet(2);
  std::vector<VehicleState> vs = {vehicle(0, Role::kEgo, 0, 0), vehicle(1, Role::kOccluder, 20, 0)};
  for (int id = 2; id < 202; ++id) vs.push_back(vehicle(id, Role::kBackground, id, 50));
  update(fleet, world_of(Time::from_ms(100), vs));
  const ScenarioPlan plan = plan_of({{"ego", Role::kEgo}, {"truck", Role::kOccluder}});
  scenarios::RunConfig c = attack(scenarios::AttackKind::kWithhold, {"truck"});
  c.attack.share = 0.25;
  Misbehaviour m(c);
  ASSERT_TRUE(m.set_senders(plan, "s.toml").ok());
  int background = 0;
  for (std::size_t k = 0; k < fleet.size(); ++k) m.join(slot(static_cast<int>(k)), fleet);
  for (std::size_t k = 2; k < fleet.size(); ++k) background += m.attacker(slot(static_cast<int>(k)));
  EXPECT_FALSE(m.attacker(slot(0)));
  EXPECT_TRUE(m.attacker(slot(1)));
  EXPECT_NEAR(background / 200.0, 0.25, 0.1);  // 3 sigma of 200 draws: 0.092

  Misbehaviour off(attack(scenarios::AttackKind::kNone, {"truck"}));  // no kind: nobody attacks
  ASSERT_TRUE(off.set_senders(plan, "s.toml").ok());
  for (std::size_t k = 0; k < fleet.size(); ++k) off.join(slot(static_cast<int>(k)), fleet);
  for (std::size_t k = 0; k < fleet.size(); ++k) EXPECT_FALSE(off.attacker(slot(static_cast<int>(k))));
}

// The truck shifts the collider's track: its message advertises the shifted track (claimed needed
// by the ego it heard) and that is what it sends; the honest van sends its own tracks.
TEST(Misbehaviour, AnAttackerAdvertisesAndSendsWhatItForged) {
  const Time now = Time::from_seconds(2);
  Fleet fleet = actor_fleet(4);
  update(fleet, world_of(now, {vehicle(0, Role::kEgo, 0, 0), vehicle(1, Role::kOccluder, 20, 0),
                               vehicle(2, Role::kCollider, 40, 20, -kPi / 2, 10), vehicle(3, Role::kOccluder, 20, 10)}));
  const perception::Track collider = make_track(5, {40, 20}, 4.6, 1.9, -kPi / 2, {0, -10}, now, /*truth=*/2);
  const perception::Track parked = make_track(6, {30, -5}, 4.6, 1.9, 0, {0, 0}, now, /*truth=*/9);
  fleet[slot(1)].tracks = {collider, parked};
  fleet[slot(3)].tracks = {parked};
  Trajectory ego_route;
  for (int k = 0; k <= 8; ++k) ego_route.waypoints.push_back({{5.0 * k, 0, 0}, now + Time::from_seconds(k), 5.0});
  for (int s : {1, 3}) fleet[slot(s)].heard.assign(fleet.size(), std::nullopt), fleet[slot(s)].heard[0] = ego_route;

  Misbehaviour m(attack(scenarios::AttackKind::kShift, {"truck"}));
  ASSERT_TRUE(m.set_senders(kPlan, "s.toml").ok());
  for (int s = 0; s < 4; ++s) m.join(slot(s), fleet);
  std::vector<ControlMessage> messages = {{slot(1), {}, {}}, {slot(3), {}, {}}};
  m.misbehave(fleet, now, messages, {}, slot(0), VehicleId{2}, ControlPlaneConfig{});

  const auto& sent = m.shared_tracks(fleet, slot(1));
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[0].id, TrackId{5});
  EXPECT_NEAR(sent[0].box.center.y(), 25.0, 1e-9);  // 5 m back along its velocity (attack.shift_m)
  EXPECT_NEAR(sent[1].box.center.x(), 30.0, 1e-9);  // the parked car is honest
  EXPECT_TRUE(m.state().forged.contains({1, 5}));
  EXPECT_FALSE(m.state().forged.contains({1, 6}));
  // The forged track is claimed needed by the ego (y = 1).
  bool claimed = false;
  for (const ObjectMapEntry& e : messages[0].objects)
    if (e.track == 5)
      for (const auto& [rx, y] : e.rewards) claimed |= rx == slot(0) && y == 1.0;
  EXPECT_TRUE(claimed);
  EXPECT_TRUE(messages[1].objects.empty() || messages[1].objects[0].track == 6);  // untouched honest map
  EXPECT_EQ(&m.shared_tracks(fleet, slot(3)), &fleet[slot(3)].tracks);
}

TEST(Misbehaviour, DefenceCountsVerdictsByWhetherTheObjectWasForged) {
  scenarios::RunConfig c = attack(scenarios::AttackKind::kShift, {"truck"});
  std::optional<results::DefenseCounts> counts;
  Misbehaviour off(c);  // no defence: nothing counted
  off.count_defense(PlannerInput{}, counts);
  EXPECT_FALSE(counts);
  EXPECT_EQ(off.defense(), nullptr);

  c.defense.plausibility = true;
  c.perception.range_m = 80;
  Misbehaviour m(c);
  ASSERT_NE(m.defense(), nullptr);
  EXPECT_EQ(m.defense()->range_m, 80.0);
  ASSERT_TRUE(m.set_senders(kPlan, "s.toml").ok());
  // A forged track of sender 1 (as misbehave records it).
  const Time now = Time::from_seconds(2);
  Fleet fleet = actor_fleet(2);
  update(fleet, world_of(now, {vehicle(0, Role::kEgo, 0, 0), vehicle(1, Role::kOccluder, 20, 0)}));
  fleet[slot(1)].tracks = {make_track(5, {40, 20}, 4.6, 1.9, 0, {0, -10}, now, 2)};
  fleet[slot(1)].heard.assign(2, std::nullopt);
  m.join(slot(1), fleet);
  std::vector<ControlMessage> messages = {{slot(1), {}, {}}};
  m.misbehave(fleet, now, messages, {}, slot(0), VehicleId{2}, ControlPlaneConfig{});
  PlannerInput in;
  using perception::Verdict;
  in.checked = {{VehicleId{1}, TrackId{5}, Verdict::kContradicted}, {VehicleId{1}, TrackId{7}, Verdict::kAccepted},
                {VehicleId{3}, TrackId{5}, Verdict::kFreeSpace}, {VehicleId{0}, TrackId{1}, Verdict::kOwn}};
  m.count_defense(in, counts);
  ASSERT_TRUE(counts);
  EXPECT_EQ(*counts, (results::DefenseCounts{1, 1, 2, 1}));
  EXPECT_TRUE(m.rejected(VehicleId{1}, TrackId{5}));
  EXPECT_TRUE(m.rejected(VehicleId{3}, TrackId{5}));
  EXPECT_FALSE(m.rejected(VehicleId{1}, TrackId{7}));
  m.count_defense(PlannerInput{}, counts);  // the verdicts are the latest interval's
  EXPECT_FALSE(m.rejected(VehicleId{1}, TrackId{5}));
  EXPECT_EQ(counts->malicious, 1);
}

}  // namespace
}  // namespace autocast::sim
