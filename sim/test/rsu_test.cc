// The RSU stage: hearing object maps over the lossy channel, the scheduling domain and problem,
// forgetting a vehicle that left.
#include <algorithm>

#include <gtest/gtest.h>

#include "scheduler/problem.h"
#include "sim/rsu.h"
#include "sim/test/stage_fixtures.h"

namespace autocast::sim {
namespace {

using testing::actor_fleet;
using testing::update;
using testing::vehicle;
using testing::world_of;

using testing::slot;

ObjectMapEntry entry(int track, std::int64_t bytes, std::vector<std::pair<SensorSlot, double>> rewards) {
  return ObjectMapEntry{track, bytes, std::move(rewards)};
}

ControlMessage message(int sender, int track) { return ControlMessage{slot(sender), {}, {entry(track, 100, {})}}; }

// Actors 0 (x = 0) and 1 (x = 100), background 5 in slot 2 (x = 151.5) and 6 in slot 3 (x = 152).
Fleet four(bool with_slot3 = true) {
  Fleet f = actor_fleet(2);
  std::vector<VehicleState> vs{vehicle(0, Role::kEgo, 0, 0), vehicle(1, Role::kCollider, 100, 0), vehicle(5, Role::kBackground, 151.5, 0)};
  if (with_slot3) vs.push_back(vehicle(6, Role::kBackground, 152, 0));
  update(f, world_of(Time{}, vs));
  return f;
}

TEST(HearObjectMaps, ChanceOneHearsAllChanceZeroKeepsTheLastOwnAlwaysArrives) {
  Fleet f = four();
  RsuState rsu;
  RngStream rng(11);
  std::vector<SensorSlot> asked;
  hear_object_maps(rsu, f, {message(0, 1), message(1, 2), message(2, 3), message(3, 4)}, std::nullopt,
                   [&](SensorSlot s) { asked.push_back(s); return 1.0; }, rng);
  EXPECT_EQ(asked, (std::vector<SensorSlot>{slot(0), slot(1), slot(2), slot(3)}));  // per message, in order
  ASSERT_EQ(rsu.maps.size(), 4u);
  for (int s = 0; s < 4; ++s) EXPECT_EQ(rsu.maps.at(s), std::vector<ObjectMapEntry>{entry(s + 1, 100, {})});

  // Every new map is lost: the old ones stay.
  hear_object_maps(rsu, f, {message(0, 11), message(1, 12), message(2, 13), message(3, 14)}, std::nullopt,
                   [](SensorSlot) { return 0.0; }, rng);
  for (int s = 0; s < 4; ++s) EXPECT_EQ(rsu.maps.at(s)[0].track, s + 1);

  // The cluster head's own map arrives whatever the chance.
  hear_object_maps(rsu, f, {message(0, 21), message(1, 22)}, slot(1), [](SensorSlot) { return 0.0; }, rng);
  EXPECT_EQ(rsu.maps.at(0)[0].track, 1);
  EXPECT_EQ(rsu.maps.at(1)[0].track, 22);
}

TEST(HearObjectMaps, MapsOfVehiclesNoLongerPresentAreDropped) {
  Fleet f = four();
  RsuState rsu;
  RngStream rng(11);
  hear_object_maps(rsu, f, {message(0, 1), message(3, 4)}, std::nullopt, [](SensorSlot) { return 1.0; }, rng);
  ASSERT_TRUE(rsu.maps.contains(3));
  update(f, world_of(Time::from_ms(100), {vehicle(0, Role::kEgo, 0, 0), vehicle(1, Role::kCollider, 100, 0),
                                          vehicle(5, Role::kBackground, 151.5, 0)}));  // 6 (slot 3) left
  hear_object_maps(rsu, f, {}, std::nullopt, [](SensorSlot) { return 1.0; }, rng);
  EXPECT_FALSE(rsu.maps.contains(3));
  EXPECT_TRUE(rsu.maps.contains(0));
}

TEST(SchedulingProblem, DomainInterestsAndChannelMatrix) {
  Fleet f = four();
  RsuState rsu;
  rsu.maps[0] = {entry(1, 1000, {{slot(2), 0.5}, {slot(1), 1.0}}),  // receivers out of order
                 entry(2, 300, {{slot(3), 1.0}}),                    // only an out-of-domain receiver: dropped
                 entry(3, 0, {{slot(3), 1.0}, {slot(1), 0.25}})};    // 0 bytes -> 1
  rsu.maps[2] = {entry(5, 200, {{slot(0), 0.7}})};
  rsu.maps[3] = {entry(4, 100, {{slot(0), 1.0}})};  // its sender is outside the domain
  const RsuConfig cfg{150.0, 1.79, {}};
  const auto frames = scheduler::make_frames(7.2e6, Time::from_ms(100), 4);
  ASSERT_TRUE(frames.ok());
  const auto chance = [](SensorSlot a, SensorSlot b) { return 0.5 + 0.1 * a.value + 0.01 * b.value; };
  const DomainProblem dp = scheduling_problem(rsu, f, Eigen::Vector2d(0, 0), cfg, chance, *frames);

  // 151.5 m is inside 150 + 1.79, 152 m is not.
  EXPECT_EQ(dp.domain, (std::vector<SensorSlot>{slot(0), slot(1), slot(2)}));
  const scheduler::SchedulingProblem& p = dp.problem;
  EXPECT_EQ(p.vehicles, (std::vector<VehicleId>{VehicleId{0}, VehicleId{1}, VehicleId{5}}));
  ASSERT_EQ(p.objects.size(), 3u);
  EXPECT_EQ(p.objects[0].owner, 0);
  EXPECT_EQ(p.objects[0].id, ObjectId{1});
  EXPECT_EQ(p.objects[0].size_bytes, 1000);
  EXPECT_EQ(p.objects[0].interests, (std::vector<scheduler::Interest>{{1, 1.0}, {2, 0.5}}));
  EXPECT_EQ(p.objects[1].id, ObjectId{3});
  EXPECT_EQ(p.objects[1].size_bytes, 1);
  EXPECT_EQ(p.objects[1].interests, (std::vector<scheduler::Interest>{{1, 0.25}}));
  EXPECT_EQ(p.objects[2].owner, 2);  // slot 2 is problem vehicle 2
  EXPECT_EQ(p.objects[2].id, ObjectId{5});
  EXPECT_EQ(p.objects[2].interests, (std::vector<scheduler::Interest>{{0, 0.7}}));
  ASSERT_EQ(p.p.size(), 9u);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      EXPECT_DOUBLE_EQ(p.p_ij(a, b), a == b ? 1.0 : 0.5 + 0.1 * a + 0.01 * b) << a << "," << b;
  EXPECT_EQ(p.frames, *frames);
  EXPECT_TRUE(p.validate().ok()) << p.validate().error().message;
}

TEST(SchedulingProblem, AVehicleNearerAnotherRsuIsInThatRsusDomain) {
  Fleet f = four();  // slots at x = 0, 100, 151.5 (and 152, outside)
  // Another RSU at x = 200: 151.5 is nearer it; 100 is as near to both and stays.
  const RsuConfig cfg{150.0, 1.79, {Eigen::Vector2d(200, 0)}};
  const DomainProblem dp = scheduling_problem(RsuState{}, f, Eigen::Vector2d(0, 0), cfg, [](SensorSlot, SensorSlot) { return 0.9; }, {});
  EXPECT_EQ(dp.domain, (std::vector<SensorSlot>{slot(0), slot(1)}));
}

TEST(WithinReach, IsTheUnionOfTheDomainsOfPresentVehicles) {
  Fleet f = four();  // slots at x = 0, 100, 151.5, 152
  const RsuConfig cfg{150.0, 1.79, {}};
  const double reach = cfg.domain_radius_m + cfg.guard_m;
  const std::vector<bool> one = within_reach(f, {Eigen::Vector2d(0, 0)}, reach);
  EXPECT_EQ(one, (std::vector<bool>{true, true, true, false}));
  // The same vehicles as the one RSU's domain.
  const DomainProblem dp = scheduling_problem(RsuState{}, f, Eigen::Vector2d(0, 0), cfg, [](SensorSlot, SensorSlot) { return 0.9; }, {});
  for (std::size_t s = 0; s < one.size(); ++s)
    EXPECT_EQ(one[s], std::find(dp.domain.begin(), dp.domain.end(), slot(static_cast<int>(s))) != dp.domain.end()) << s;
  EXPECT_EQ(within_reach(f, {Eigen::Vector2d(0, 0), Eigen::Vector2d(300, 0)}, reach), (std::vector<bool>(4, true)));
  EXPECT_EQ(within_reach(f, {}, reach), (std::vector<bool>(4, false)));
  Fleet g = actor_fleet(3);
  update(g, world_of(Time{}, {vehicle(0, Role::kEgo, 0, 0), vehicle(2, Role::kOccluder, 10, 0)}));  // actor 1 absent
  EXPECT_EQ(within_reach(g, {Eigen::Vector2d(0, 0)}, reach), (std::vector<bool>{true, false, true}));
}

TEST(SchedulingProblem, AbsentVehiclesAreNotInTheDomain) {
  Fleet f = actor_fleet(3);
  update(f, world_of(Time{}, {vehicle(0, Role::kEgo, 0, 0), vehicle(2, Role::kOccluder, 10, 0)}));  // actor 1 absent
  RsuState rsu;
  rsu.maps[0] = {entry(1, 100, {{slot(1), 1.0}, {slot(2), 1.0}})};
  const DomainProblem dp = scheduling_problem(rsu, f, Eigen::Vector2d(0, 0), RsuConfig{}, [](SensorSlot, SensorSlot) { return 0.9; }, {});
  EXPECT_EQ(dp.domain, (std::vector<SensorSlot>{slot(0), slot(2)}));
  ASSERT_EQ(dp.problem.objects.size(), 1u);
  EXPECT_EQ(dp.problem.objects[0].interests, (std::vector<scheduler::Interest>{{1, 1.0}}));  // slot 2 -> index 1
}

TEST(RsuState, ForgetRemovesTheMapAndTheRewardsToTheSlot) {
  RsuState rsu;
  rsu.maps[0] = {entry(1, 100, {{slot(1), 1.0}, {slot(2), 0.5}}), entry(2, 100, {{slot(2), 1.0}})};
  rsu.maps[1] = {entry(3, 100, {{slot(0), 1.0}, {slot(2), 1.0}})};
  rsu.maps[2] = {entry(4, 100, {{slot(0), 1.0}})};
  rsu.forget(slot(2));
  EXPECT_FALSE(rsu.maps.contains(2));
  ASSERT_EQ(rsu.maps.size(), 2u);
  EXPECT_EQ(rsu.maps.at(0), (std::vector<ObjectMapEntry>{entry(1, 100, {{slot(1), 1.0}}), entry(2, 100, {})}));
  EXPECT_EQ(rsu.maps.at(1), (std::vector<ObjectMapEntry>{entry(3, 100, {{slot(0), 1.0}})}));
}

}  // namespace
}  // namespace autocast::sim
