// The fleet stage: slots of actors and background vehicles, join/leave with slot reuse, what a leaver
// takes with it, radio node mapping, LiDAR frame phases.
#include <gtest/gtest.h>

#include <set>

#include "perception/fusion.h"
#include "sim/fleet.h"
#include "sim/test/stage_fixtures.h"

namespace autocast::sim {
namespace {

using testing::actor_fleet;
using testing::update;
using testing::vehicle;
using testing::world_of;

using testing::slot;

Trajectory still_at(double x, Time t) {
  Trajectory tr;
  tr.waypoints = {Waypoint{Pose2{x, 0, 0}, t, 0.0}};
  return tr;
}

TEST(Fleet, ActorsFirstThenBackgroundInVehicleIdOrder) {
  Fleet f = actor_fleet(2);
  EXPECT_EQ(f.size(), 2u);
  EXPECT_EQ(f.actor_slots(), 2u);
  // World vehicles are ordered by id: 3, 5, 8 take slots 2, 3, 4.
  const auto ch = update(f, world_of(Time{}, {vehicle(0, Role::kEgo, 0, 0), vehicle(1, Role::kCollider, 10, 0),
                                              vehicle(3, Role::kBackground, 20, 0), vehicle(5, Role::kBackground, 30, 0),
                                              vehicle(8, Role::kBackground, 40, 0)}));
  ASSERT_EQ(f.size(), 5u);
  EXPECT_EQ(f[slot(0)].id, VehicleId{0});
  EXPECT_EQ(f[slot(1)].id, VehicleId{1});
  EXPECT_EQ(f[slot(2)].id, VehicleId{3});
  EXPECT_EQ(f[slot(3)].id, VehicleId{5});
  EXPECT_EQ(f[slot(4)].id, VehicleId{8});
  EXPECT_FALSE(f[slot(0)].background());
  EXPECT_EQ(f[slot(1)].actor, std::optional<std::size_t>(1));
  EXPECT_TRUE(f[slot(2)].background());
  for (const auto& v : f.vehicles()) {
    EXPECT_TRUE(v.present);
    EXPECT_EQ(v.heard.size(), 5u);  // one entry per slot
  }
  EXPECT_DOUBLE_EQ(f[slot(3)].state.pose.x_m, 30.0);  // states are the world's
  EXPECT_TRUE(ch.released.empty());
  EXPECT_TRUE(ch.reused.empty());
  EXPECT_EQ(ch.nodes, 6);  // 5 vehicles + the RSU
  EXPECT_EQ(f.slot_of_actor(1), std::optional<SensorSlot>(slot(1)));
  EXPECT_EQ(f.slot_of_actor(2), std::nullopt);
}

TEST(Fleet, EquipPolicyByShareAndTypeDrawnPerVehicleName) {
  VehicleState car = vehicle(3, Role::kBackground, 0, 0), truck = vehicle(4, Role::kBackground, 0, 0);
  car.name = "car.0";
  car.vtype = "sedan";
  car.sumo_vclass = "passenger";
  truck.name = "lorry.0";
  truck.vtype = "lorry";
  truck.sumo_vclass = "truck";
  EXPECT_TRUE((EquipPolicy{1.0, {}}.equips(1, car)));
  EXPECT_FALSE((EquipPolicy{0.0, {}}.equips(1, car)));
  EXPECT_FALSE((EquipPolicy{1.0, {"truck"}}.equips(1, car)));  // by SUMO vClass
  EXPECT_TRUE((EquipPolicy{1.0, {"truck"}}.equips(1, truck)));
  EXPECT_TRUE((EquipPolicy{1.0, {"sedan"}}.equips(1, car)));   // by vType id
  // The draw depends on the name, not the arrival order (vehicle id), and nests as the share grows.
  int equipped = 0;
  for (int k = 0; k < 1000; ++k) {
    VehicleState v = vehicle(k, Role::kBackground, 0, 0);
    v.name = std::string("f.").append(std::to_string(k));
    const bool at_30 = EquipPolicy{0.3, {}}.equips(7, v);
    VehicleState same = v;
    same.id = VehicleId{5000 + k};
    EXPECT_EQ(at_30, (EquipPolicy{0.3, {}}.equips(7, same)));
    if (at_30) {
      EXPECT_TRUE((EquipPolicy{0.6, {}}.equips(7, v)));
    }
    equipped += at_30 ? 1 : 0;
  }
  EXPECT_NEAR(equipped, 300, 45);  // binomial(1000, 0.3): sigma 14.5, 3 sigma
}

TEST(Fleet, UnequippedBackgroundVehiclesTakeNoSlotAndRsusTakeNodes) {
  Fleet f = actor_fleet(1);
  f.set_rsu_count(2);
  f.set_equip_policy(EquipPolicy{1.0, {"lorry"}});
  VehicleState lorry = vehicle(2, Role::kBackground, 20, 0);
  lorry.vtype = "lorry";
  update(f, world_of(Time{}, {vehicle(0, Role::kEgo, 0, 0), vehicle(1, Role::kBackground, 10, 0), lorry}));
  ASSERT_EQ(f.size(), 2u);  // the ego and the lorry
  EXPECT_EQ(f[slot(1)].id, VehicleId{2});
  EXPECT_EQ(f.rsu_node(0), RadioNode{1});
  EXPECT_EQ(f.rsu_node(1), RadioNode{2});
  EXPECT_EQ(f.node_of(slot(1)), RadioNode{3});
  EXPECT_EQ(f.slot_of(RadioNode{2}), std::nullopt);
  EXPECT_EQ(f.slot_of(RadioNode{3}), std::optional<SensorSlot>(slot(1)));
  EXPECT_EQ(f.node_count(), 4);
}

TEST(Fleet, NodeMappingActorsThenRsuThenBackground) {
  Fleet f = actor_fleet(2);
  update(f, world_of(Time{}, {vehicle(0, Role::kEgo, 0, 0), vehicle(1, Role::kCollider, 10, 0),
                              vehicle(4, Role::kBackground, 20, 0), vehicle(6, Role::kBackground, 30, 0)}));
  EXPECT_EQ(f.rsu_node(), RadioNode{2});
  EXPECT_EQ(f.node_of(slot(0)), RadioNode{0});
  EXPECT_EQ(f.node_of(slot(1)), RadioNode{1});
  EXPECT_EQ(f.node_of(slot(2)), RadioNode{3});
  EXPECT_EQ(f.node_of(slot(3)), RadioNode{4});
  EXPECT_EQ(f.node_count(), 5);
  EXPECT_EQ(f.slot_of(RadioNode{2}), std::nullopt);  // the RSU
  for (int s = 0; s < 4; ++s) EXPECT_EQ(f.slot_of(f.node_of(slot(s))), std::optional<SensorSlot>(slot(s)));
}

TEST(Fleet, LeaverFreesItsSlotAndEveryoneForgetsIt) {
  Fleet f = actor_fleet(2);
  const auto ego = vehicle(0, Role::kEgo, 0, 0), col = vehicle(1, Role::kCollider, 10, 0);
  const auto b3 = vehicle(3, Role::kBackground, 20, 0), b5 = vehicle(5, Role::kBackground, 30, 0),
             b8 = vehicle(8, Role::kBackground, 40, 0);
  update(f, world_of(Time{}, {ego, col, b3, b5, b8}));
  ASSERT_EQ(f.size(), 5u);
  // Everybody heard everybody, and holds an object from slot 2 and one from slot 3 (vehicle 5).
  for (std::size_t i = 0; i < f.size(); ++i) {
    for (std::size_t j = 0; j < f.size(); ++j)
      if (i != j) f.vehicles()[i].heard[j] = still_at(static_cast<double>(j), Time{});
    f.vehicles()[i].inbox[{2, 11}] = perception::SharedObject{};
    f.vehicles()[i].inbox[{3, 12}] = perception::SharedObject{};
  }
  f[slot(3)].tracks.push_back(perception::Track{});

  const auto left = update(f, world_of(Time::from_ms(100), {ego, col, b3, b8}));
  EXPECT_EQ(left.released, std::vector<SensorSlot>{slot(3)});
  EXPECT_TRUE(left.reused.empty());
  EXPECT_EQ(f.size(), 5u);  // the slot stays, free
  EXPECT_FALSE(f[slot(3)].present);
  EXPECT_TRUE(f[slot(3)].tracks.empty());
  EXPECT_TRUE(f[slot(3)].inbox.empty());
  for (const auto& h : f[slot(3)].heard) EXPECT_FALSE(h.has_value());
  for (int i : {0, 1, 2, 4}) {
    const FleetVehicle& v = f[slot(i)];
    EXPECT_TRUE(v.present);
    EXPECT_FALSE(v.heard[3].has_value()) << "slot " << i;
    EXPECT_FALSE(v.inbox.contains({3, 12})) << "slot " << i;
    EXPECT_TRUE(v.inbox.contains({2, 11})) << "slot " << i;      // others' objects stay
    EXPECT_TRUE(v.heard[i == 2 ? 4 : 2].has_value()) << "slot " << i;  // and others' trajectories
  }

  // 9 and 10 enter: 9 (lower id) reuses the free slot 3, 10 takes a new slot 5.
  const auto joined = update(f, world_of(Time::from_ms(200), {ego, col, b3, b8, vehicle(9, Role::kBackground, 50, 0),
                                                             vehicle(10, Role::kBackground, 60, 0)}));
  EXPECT_TRUE(joined.released.empty());
  EXPECT_EQ(joined.reused, std::vector<SensorSlot>{slot(3)});
  EXPECT_EQ(joined.nodes, 7);
  ASSERT_EQ(f.size(), 6u);
  EXPECT_EQ(f[slot(3)].id, VehicleId{9});
  EXPECT_EQ(f[slot(5)].id, VehicleId{10});
  EXPECT_TRUE(f[slot(3)].present);
  EXPECT_DOUBLE_EQ(f[slot(3)].state.pose.x_m, 50.0);
  for (const auto& v : f.vehicles()) EXPECT_EQ(v.heard.size(), 6u);
  for (const auto& h : f[slot(3)].heard) EXPECT_FALSE(h.has_value());  // the newcomer heard nobody yet
}

// A leaver's cloud is emptied, and the vehicle that takes its slot starts from an empty cloud (the
// slot keeps only the buffers' capacity); LiDAR CPU of vehicles that left still counts.
TEST(Fleet, ReusedSlotStartsWithAnEmptyCloudAndLidarCpuOutlivesTheLeaver) {
  Fleet f = actor_fleet(1);
  EXPECT_FALSE(f[slot(0)].measure_lidar_cpu);  // off unless asked for
  f.measure_lidar_cpu();
  EXPECT_TRUE(f[slot(0)].measure_lidar_cpu);
  const auto ego = vehicle(0, Role::kEgo, 0, 0);
  update(f, world_of(Time{}, {ego, vehicle(2, Role::kBackground, 0, 5)}));
  EXPECT_TRUE(f[slot(1)].measure_lidar_cpu);  // and on for those who join later
  FleetVehicle& leaver = f[slot(1)];
  leaver.cloud.points_world.assign(1000, Eigen::Vector3f(1, 2, 3));
  leaver.cloud.tags.assign(1000, perception::HitTag{perception::HitKind::kVehicle, VehicleId{0}});
  leaver.cloud.time = Time::from_ms(50);
  leaver.cloud.sensor_vehicle = VehicleId{2};
  leaver.cloud.rays_cast = 1234;
  leaver.lidar_cpu_ns = 3'000'000;
  f[slot(0)].lidar_cpu_ns = 1'000'000;
  EXPECT_DOUBLE_EQ(f.lidar_cpu_s(), 0.004);

  update(f, world_of(Time::from_ms(100), {ego}));
  EXPECT_TRUE(f[slot(1)].cloud.points_world.empty());
  EXPECT_TRUE(f[slot(1)].cloud.tags.empty());
  EXPECT_DOUBLE_EQ(f.lidar_cpu_s(), 0.004);  // the leaver's 3 ms stay

  const auto joined = update(f, world_of(Time::from_ms(200), {ego, vehicle(7, Role::kBackground, 0, 10)}));
  ASSERT_EQ(joined.reused, std::vector<SensorSlot>{slot(1)});
  const perception::PointCloud& cloud = f[slot(1)].cloud;
  EXPECT_TRUE(cloud.points_world.empty());
  EXPECT_TRUE(cloud.tags.empty());
  EXPECT_EQ(cloud.time, Time{});
  EXPECT_EQ(cloud.sensor_vehicle, VehicleId{});
  EXPECT_EQ(cloud.rays_cast, 0u);
  EXPECT_EQ(f[slot(1)].lidar_cpu_ns, 0);
  EXPECT_DOUBLE_EQ(f.lidar_cpu_s(), 0.004);
}

TEST(Fleet, LowestFreeSlotIsReusedFirst) {
  Fleet f = actor_fleet(1);
  const auto ego = vehicle(0, Role::kEgo, 0, 0);
  update(f, world_of(Time{}, {ego, vehicle(2, Role::kBackground, 0, 5), vehicle(3, Role::kBackground, 0, 10),
                              vehicle(4, Role::kBackground, 0, 15)}));
  // 4 (slot 3) and 2 (slot 1) leave; 7 enters: it takes slot 1, not 3.
  const auto ch = update(f, world_of(Time::from_ms(100), {ego, vehicle(3, Role::kBackground, 0, 10),
                                                         vehicle(7, Role::kBackground, 0, 20)}));
  EXPECT_EQ(ch.released, (std::vector<SensorSlot>{slot(1), slot(3)}));  // in vehicle-id order
  EXPECT_EQ(ch.reused, std::vector<SensorSlot>{slot(1)});
  EXPECT_EQ(f[slot(1)].id, VehicleId{7});
  EXPECT_FALSE(f[slot(3)].present);
  EXPECT_EQ(f.size(), 4u);
}

TEST(Fleet, RandomPhasesInPeriodDistinctAndReproducible) {
  const auto world = world_of(Time{}, {vehicle(0, Role::kEgo, 0, 0), vehicle(1, Role::kCollider, 10, 0),
                                       vehicle(2, Role::kBackground, 20, 0), vehicle(3, Role::kBackground, 30, 0),
                                       vehicle(4, Role::kBackground, 40, 0)});
  Fleet a = actor_fleet(2, 42, true), b = actor_fleet(2, 42, true), c = actor_fleet(2, 43, true);
  update(a, world);
  update(b, world);
  update(c, world);
  std::set<std::int64_t> distinct;
  int differ_by_seed = 0;
  for (int s = 0; s < 5; ++s) {
    const Time ph = a[slot(s)].phase;
    EXPECT_GE(ph, Time{});
    EXPECT_LT(ph, Time::from_ms(100));
    distinct.insert(ph.ns);
    EXPECT_EQ(ph, b[slot(s)].phase);  // same seed, same phases
    differ_by_seed += ph != c[slot(s)].phase;
  }
  EXPECT_EQ(distinct.size(), 5u);
  EXPECT_EQ(differ_by_seed, 5);

  // The phase follows the vehicle, not the slot: vehicle 9 in a reused slot 2 or a fresh slot 3.
  Fleet reuse = actor_fleet(2, 42, true), fresh = actor_fleet(2, 42, true);
  const auto ego = vehicle(0, Role::kEgo, 0, 0), col = vehicle(1, Role::kCollider, 10, 0);
  update(reuse, world_of(Time{}, {ego, col, vehicle(5, Role::kBackground, 0, 5)}));
  update(reuse, world_of(Time::from_ms(100), {ego, col, vehicle(9, Role::kBackground, 0, 5)}));
  update(fresh, world_of(Time{}, {ego, col, vehicle(6, Role::kBackground, 0, 5), vehicle(9, Role::kBackground, 0, 5)}));
  ASSERT_EQ(reuse[slot(2)].id, VehicleId{9});
  ASSERT_EQ(fresh[slot(3)].id, VehicleId{9});
  EXPECT_EQ(reuse[slot(2)].phase, fresh[slot(3)].phase);

  Fleet aligned = actor_fleet(2, 42, false);
  update(aligned, world);
  for (const auto& v : aligned.vehicles()) EXPECT_EQ(v.phase, Time{});
}

TEST(Fleet, ActorAbsentFromTheWorldIsNotPresent) {
  Fleet f = actor_fleet(2);
  update(f, world_of(Time{}, {vehicle(0, Role::kEgo, 0, 0)}));
  EXPECT_TRUE(f[slot(0)].present);
  EXPECT_FALSE(f[slot(1)].present);
  EXPECT_EQ(f.size(), 2u);  // an actor keeps its slot
}

}  // namespace
}  // namespace autocast::sim
