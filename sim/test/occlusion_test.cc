// The red-light world occludes as the scenario intends: when the collider is 40 m from the conflict
// point, the ego's own LiDAR has no point on it while the first truck's LiDAR has (issue 3).
#include <gtest/gtest.h>

#include "perception/lidar.h"
#include "perception/scene.h"
#include "sim/run.h"

namespace autocast::sim {
namespace {

int points_on(const perception::PointCloud& cloud, VehicleId target) {
  int n = 0;
  for (const auto& tag : cloud.tags) n += tag.kind == perception::HitKind::kVehicle && tag.vehicle == target;
  return n;
}

TEST(RedLight, TrucksHideTheColliderFromTheEgoButNotFromTheFirstTruck) {
  for (double speed : {20.0, 30.0, 40.0}) {
    auto sc = scenarios::load_scenario("red_light", {"collider_speed_kmh=" + std::to_string(speed)});
    ASSERT_TRUE(sc.ok()) << sc.error().message;
    auto at = scene_when(*sc, [](const WorldSnapshot& w, const ScenarioPlan& plan) {
      const VehicleState* c = w.find("collider");
      return c && (c->pose.position() - plan.conflict_point).norm() <= 40.0;
    });
    ASSERT_TRUE(at.ok()) << at.error().message;
    const VehicleState* ego = at->world.find("ego");
    const VehicleState* truck = at->world.find("occluder");
    const VehicleState* collider = at->world.find("collider");
    ASSERT_TRUE(ego && truck && collider);
    auto scene = perception::Scene::build(at->network);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    ASSERT_TRUE((*scene)->update(at->world).ok());
    perception::LidarConfig lc;  // HDL-64E at its datasheet resolution
    lc.mount_above_roof_m = 0.5;
    auto ego_lidar = perception::Lidar::create(lc, 1, ego->id);
    auto truck_lidar = perception::Lidar::create(lc, 1, truck->id);
    ASSERT_TRUE(ego_lidar.ok() && truck_lidar.ok());
    const auto ego_cloud = ego_lidar->scan(**scene, *ego, at->world.time);
    const auto truck_cloud = truck_lidar->scan(**scene, *truck, at->world.time);
    EXPECT_EQ(points_on(ego_cloud, collider->id), 0) << speed << " km/h";
    EXPECT_GT(points_on(truck_cloud, collider->id), 20) << speed << " km/h";
  }
}

}  // namespace
}  // namespace autocast::sim
