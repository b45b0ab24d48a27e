#include "perception/scene.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "perception/test/test_util.h"
#include "sim/core/rng.h"

namespace autocast::perception {
namespace {

using testing::make_scene;
using testing::plaza;
using testing::vehicle;

// Analytic ray / oriented 3-D box (vertical extrusion of an OrientedBox2) entry distance, slab method.
double ray_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const VehicleState& v) {
  const Eigen::Vector2d f(std::cos(v.pose.heading_rad), std::sin(v.pose.heading_rad)), l(-f.y(), f.x());
  const Eigen::Vector2d rel = o.head<2>() - v.pose.position();
  const double org[3] = {rel.dot(f), rel.dot(l), o.z() - v.z_m - v.height_m / 2};
  const double dir[3] = {d.head<2>().dot(f), d.head<2>().dot(l), d.z()};
  const double half[3] = {v.length_m / 2, v.width_m / 2, v.height_m / 2};
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-15) {
      if (std::abs(org[a]) > half[a]) return -1;
      continue;
    }
    double u = (-half[a] - org[a]) / dir[a], w = (half[a] - org[a]) / dir[a];
    if (u > w) std::swap(u, w);
    t0 = std::max(t0, u);
    t1 = std::min(t1, w);
    if (t0 > t1) return -1;
  }
  return t0;
}

struct BoxRayCase {
  const char* name;
  double bx, by, heading, L, W, H, z;      // the box (a bus: one exact box prototype)
  double ox, oy, oz, dx, dy, dz;           // the ray
};

class RayBoxTest : public ::testing::TestWithParam<BoxRayCase> {};

TEST_P(RayBoxTest, AnalyticDistanceWithin1e4) {
  const auto& c = GetParam();
  WorldSnapshot w;
  VehicleState b = vehicle(0, VehicleClass::kBus, c.bx, c.by, c.heading, c.L, c.W, c.H);
  b.z_m = c.z;
  w.vehicles = {b};
  auto scene = make_scene(plaza(), w);
  const Eigen::Vector3d o(c.ox, c.oy, c.oz);
  const Eigen::Vector3d d = Eigen::Vector3d(c.dx, c.dy, c.dz).normalized();
  const double expect = ray_box(o, d, b);
  ASSERT_GT(expect, 0) << "case must hit the box";
  for (TraceMode mode : {TraceMode::kSingle, TraceMode::kPacket16}) {
    for (bool analytic : {false, true}) {
      Ray r{o.cast<float>(), d.cast<float>(), 0.0f, 500.0f};
      Hit h;
      scene->trace(std::span<const Ray>(&r, 1), std::span<Hit>(&h, 1), TraceOptions{mode, analytic});
      ASSERT_TRUE(h.hit);
      EXPECT_NEAR(h.t, expect, 1e-4) << c.name;
      EXPECT_EQ(h.tag.kind, HitKind::kVehicle);
      EXPECT_EQ(h.tag.vehicle, VehicleId{0});
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Boxes, RayBoxTest, ::testing::Values(
    BoxRayCase{"head_on", 20, 0, 0, 10, 2.5, 3, 0, 0, 0, 1, 1, 0, 0},
    BoxRayCase{"rotated_30deg", 25, 5, kPi / 6, 12, 2.5, 3.4, 0, 0, 0, 1.8, 1, 0.2, 0},
    BoxRayCase{"downward_on_roof", 10, 0, 0, 10, 2.5, 3, 0, 0, 0, 5, 1, 0, -0.3},
    BoxRayCase{"elevated_box", -30, -12, 1.0, 4.5, 1.8, 1.5, 2.0, 0, 0, 3, -30, -12.3, 0.0},
    BoxRayCase{"far_oblique", 80, 60, -0.4, 11, 2.5, 3.2, 0, 0, 0, 1.9, 80, 60.5, -0.3}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Scene, AnalyticAndTracedGroundAgree) {
  auto scene = make_scene(plaza(), {});
  for (double el : {-2.0, -10.0, -30.0, -80.0}) {
    const double e = el * kPi / 180;
    const Eigen::Vector3d d(std::cos(e), 0.0, std::sin(e));
    const double expect = 1.8 / -std::sin(e);
    for (bool analytic : {false, true}) {
      Ray r{Eigen::Vector3f(0, 0, 1.8f), d.cast<float>(), 0.0f, 200.0f};
      Hit h;
      scene->trace(std::span<const Ray>(&r, 1), std::span<Hit>(&h, 1), TraceOptions{TraceMode::kPacket16, analytic});
      ASSERT_TRUE(h.hit);
      EXPECT_NEAR(h.t, expect, 1e-4) << "elevation " << el << " analytic " << analytic;
      EXPECT_EQ(h.tag.kind, HitKind::kGround);
    }
  }
}

// All four ways of tracing (single/packet x analytic/traced ground) give the same hits on a busy scene.
TEST(Scene, TraceModesAgreeOnBusyScene) {
  RngStream rng(7);
  WorldSnapshot w;
  for (int i = 0; i < 30; ++i)
    w.vehicles.push_back(vehicle(i, static_cast<VehicleClass>(i % 5), rng.uniform(-60, 60), rng.uniform(-60, 60),
                                 rng.uniform(-kPi, kPi), rng.uniform(1, 12), rng.uniform(0.5, 2.5), rng.uniform(1, 4)));
  RoadNetwork net = plaza();
  net.buildings.push_back(Building{"b", {{70, -20}, {90, -20}, {90, 20}, {70, 20}}, 15});
  auto scene = make_scene(net, w);
  std::vector<Ray> rays;
  for (int i = 0; i < 4000; ++i) {
    const double az = rng.uniform(-kPi, kPi), el = rng.uniform(-0.4, 0.1);
    rays.push_back(Ray{Eigen::Vector3f(0, 0, 2.0f),
                       Eigen::Vector3d(std::cos(az) * std::cos(el), std::sin(az) * std::cos(el), std::sin(el)).cast<float>(),
                       0.0f, 120.0f});
  }
  std::vector<Hit> ref(rays.size()), hits(rays.size());
  scene->trace(rays, ref, TraceOptions{TraceMode::kSingle, false});
  int vehicle_hits = 0, building_hits = 0;
  for (const auto& h : ref) {
    vehicle_hits += h.hit && h.tag.kind == HitKind::kVehicle;
    building_hits += h.hit && h.tag.kind == HitKind::kBuilding;
  }
  EXPECT_GT(vehicle_hits, 100);
  EXPECT_GT(building_hits, 10);
  for (TraceMode mode : {TraceMode::kSingle, TraceMode::kPacket16})
    for (bool analytic : {false, true}) {
      scene->trace(rays, hits, TraceOptions{mode, analytic});
      int differ = 0;
      for (std::size_t i = 0; i < rays.size(); ++i) {
        if (hits[i].hit != ref[i].hit || !(hits[i].tag == ref[i].tag) || std::abs(hits[i].t - ref[i].t) > 1e-3) ++differ;
      }
      EXPECT_EQ(differ, 0) << "mode " << static_cast<int>(mode) << " analytic " << analytic;
    }
}

TEST(Scene, InstancesMoveAndDisappear) {
  auto built = Scene::build(plaza());
  ASSERT_TRUE(built.ok());
  auto& scene = **built;
  WorldSnapshot w;
  w.vehicles = {vehicle(3, VehicleClass::kBus, 10, 0, 0, 4, 2, 3)};
  ASSERT_TRUE(scene.update(w).ok());
  const Eigen::Vector3d o(0, 0, 1), d(1, 0, 0);
  EXPECT_NEAR(scene.intersect(o, d, 100).t, 8.0, 1e-4);
  w.vehicles[0].pose.x_m = 30;
  ASSERT_TRUE(scene.update(w).ok());
  EXPECT_NEAR(scene.intersect(o, d, 100).t, 28.0, 1e-4);
  w.vehicles.clear();
  ASSERT_TRUE(scene.update(w).ok());
  EXPECT_EQ(scene.vehicle_count(), 0);
  EXPECT_FALSE(scene.intersect(o, d, 100).hit);
  w.vehicles = {vehicle(3, VehicleClass::kBus, 20, 0, 0, 4, 2, 3)};
  ASSERT_TRUE(scene.update(w).ok());
  EXPECT_NEAR(scene.intersect(o, d, 100).t, 18.0, 1e-4);
}

TEST(Scene, LineOfSight) {
  RoadNetwork net = plaza();
  net.buildings.push_back(Building{"blk", {{-10, 40}, {10, 40}, {10, 60}, {-10, 60}}, 20});
  WorldSnapshot w;
  w.vehicles = {vehicle(0, VehicleClass::kTruck, 20, 0, 0, 10, 2.5, 3.5), vehicle(1, VehicleClass::kCar, 40, 0, 0, 4.5, 1.8, 1.5)};
  auto scene = make_scene(net, w);
  const auto clear = scene->query({0, -20, 1.5}, {50, -20, 1.5});
  EXPECT_EQ(clear.obstruction, LinkObstruction::kClear);
  const auto two = scene->query({0, 0, 1.0}, {60, 0, 1.0});
  EXPECT_EQ(two.obstruction, LinkObstruction::kVehicle);
  EXPECT_EQ(two.vehicle_blockers, 2);
  EXPECT_DOUBLE_EQ(two.blocker_height_m, 3.5);
  const auto bld = scene->query({0, 0, 1.5}, {0, 80, 1.5});
  EXPECT_EQ(bld.obstruction, LinkObstruction::kBuilding);
}

struct BadNet {
  const char* name;
  Building building;
  const char* expect_in_message;
};

class BadBuildingTest : public ::testing::TestWithParam<BadNet> {};

TEST_P(BadBuildingTest, ClearError) {
  RoadNetwork net = plaza();
  net.buildings.push_back(GetParam().building);
  auto s = Scene::build(net);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(GetParam().building.id), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find(GetParam().expect_in_message), std::string::npos) << s.error().message;
}

INSTANTIATE_TEST_SUITE_P(Malformed, BadBuildingTest, ::testing::Values(
    BadNet{"two_vertices", Building{"b2", {{0, 0}, {1, 0}}, 10}, "expected >= 3"},
    BadNet{"zero_area", Building{"flat", {{0, 0}, {1, 0}, {2, 0}}, 10}, "zero area"},
    BadNet{"nan_vertex", Building{"nan", {{0, 0}, {1, std::nan("")}, {2, 1}}, 10}, "non-finite"},
    BadNet{"negative_height", Building{"neg", {{0, 0}, {1, 0}, {1, 1}}, -3}, "expected > 0"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Scene, BadLaneAndVehicle) {
  RoadNetwork net;
  Lane bad;
  bad.id = "L0";
  bad.shape = {{0, 0, 0}};
  net.lanes.push_back(bad);
  auto s = Scene::build(net);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("'L0'"), std::string::npos) << s.error().message;

  auto ok = Scene::build(plaza());
  ASSERT_TRUE(ok.ok());
  WorldSnapshot w;
  w.vehicles = {vehicle(0, VehicleClass::kCar, 0, 0, 0, 0.0, 1.8, 1.5)};
  w.vehicles[0].name = "zero_len";
  auto st = (*ok)->update(w);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("zero_len"), std::string::npos) << st.error().message;
}

TEST(Scene, PrototypesDifferPerClass) {
  for (int a = 0; a < 5; ++a)
    for (int b = a + 1; b < 5; ++b) {
      const auto pa = prototype_boxes(static_cast<VehicleClass>(a)), pb = prototype_boxes(static_cast<VehicleClass>(b));
      bool same = pa.size() == pb.size();
      for (std::size_t i = 0; same && i < pa.size(); ++i) same = pa[i].min == pb[i].min && pa[i].max == pb[i].max;
      EXPECT_FALSE(same) << a << " vs " << b;
    }
}

}  // namespace
}  // namespace autocast::perception
