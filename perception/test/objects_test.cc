#include "perception/objects.h"

#include <cmath>

#include <gtest/gtest.h>

#include "perception/lidar.h"
#include "perception/test/test_util.h"
#include "sim/core/rng.h"

namespace autocast::perception {
namespace {

using testing::make_scene;
using testing::plaza;
using testing::vehicle;

// Dense points on the four sides and the top of a box (what several viewpoints together would see).
void sample_box(const OrientedBox2& b, double h, std::vector<Eigen::Vector3f>& out, std::vector<HitTag>& tags, int id) {
  const Eigen::Vector2d f(std::cos(b.heading_rad), std::sin(b.heading_rad)), l(-f.y(), f.x());
  const double step = 0.05;
  for (double u = -b.length_m / 2; u <= b.length_m / 2 + 1e-9; u += step)
    for (double v = -b.width_m / 2; v <= b.width_m / 2 + 1e-9; v += step) {
      const bool edge = std::abs(std::abs(u) - b.length_m / 2) < step / 2 || std::abs(std::abs(v) - b.width_m / 2) < step / 2;
      for (double z = 0.4; z <= h + 1e-9; z += edge ? 0.2 : 10.0) {
        const Eigen::Vector2d p = b.center + u * f + v * l;
        out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(edge ? z : h));
        tags.push_back(HitTag{HitKind::kVehicle, VehicleId{id}});
      }
    }
}

struct GridCase {
  double cell_m;
  int boxes;
};

class SeparatedBoxes : public ::testing::TestWithParam<GridCase> {};

// N separated boxes -> N objects, centres within one cell, length and width within one cell.
TEST_P(SeparatedBoxes, OneObjectPerBox) {
  const auto [cell, n] = GetParam();
  RngStream rng(11 + n);
  PointCloud pc;
  std::vector<OrientedBox2> truth;
  while (static_cast<int>(truth.size()) < n) {
    OrientedBox2 b{{rng.uniform(-50, 50), rng.uniform(-50, 50)}, rng.uniform(3, 12), rng.uniform(1.5, 2.6), rng.uniform(-kPi, kPi)};
    bool apart = true;
    for (const auto& o : truth) apart = apart && box_distance(o, b) > 3 * cell;
    if (!apart) continue;
    sample_box(b, rng.uniform(1.4, 3.5), pc.points_world, pc.tags, static_cast<int>(truth.size()));
    truth.push_back(b);
  }
  ExtractionConfig c;
  c.cell_m = cell;
  ObjectExtractor ex(nullptr, c);
  const auto objs = ex.extract(pc);
  ASSERT_EQ(static_cast<int>(objs.size()), n);
  for (const auto& o : objs) {
    ASSERT_TRUE(o.truth_vehicle.valid());
    const OrientedBox2& t = truth[o.truth_vehicle.value];
    EXPECT_LE((o.box.center - t.center).norm(), cell) << "object " << o.id.value;
    EXPECT_NEAR(o.box.length_m, t.length_m, cell);
    EXPECT_NEAR(o.box.width_m, t.width_m, cell);
    EXPECT_EQ(o.payload_bytes, static_cast<std::int64_t>(o.points_world.size()) * 24);
  }
}

INSTANTIATE_TEST_SUITE_P(Cells, SeparatedBoxes,
                         ::testing::Values(GridCase{0.25, 5}, GridCase{0.4, 8}, GridCase{0.5, 12}, GridCase{0.4, 1}));

// From a real scan: N vehicles around the sensor give N objects, each mostly one vehicle's points.
TEST(Objects, LidarScanGivesOneObjectPerVehicle) {
  WorldSnapshot w;
  w.vehicles = {vehicle(0, VehicleClass::kCar, 0, 0, 0, 4.5, 1.8, 1.5)};
  const double ring[6][3] = {{12, 0, 0.5}, {-10, 6, 0}, {0, -14, 1.2}, {18, 15, -0.6}, {-20, -12, 2.4}, {5, 22, 1.6}};
  for (int i = 0; i < 6; ++i)
    w.vehicles.push_back(vehicle(i + 1, i % 2 ? VehicleClass::kTruck : VehicleClass::kCar, ring[i][0], ring[i][1], ring[i][2],
                                 i % 2 ? 10 : 4.5, i % 2 ? 2.5 : 1.8, i % 2 ? 3.5 : 1.5));
  const RoadNetwork net = plaza();
  auto scene = make_scene(net, w);
  auto lidar = Lidar::create(LidarConfig{}, 1, VehicleId{0});
  const PointCloud pc = lidar->scan(*scene, w.vehicles[0], Time{});
  auto map = DrivableMap::build(net, 0.25);
  ASSERT_TRUE(map.ok());
  ObjectExtractor ex(&*map, ExtractionConfig{});
  OccupancyGrid grid;
  const auto objs = ex.extract(pc, &grid);
  for (const auto& o : objs)
    std::printf("object %d: truth %d, %zu points, centre (%.2f, %.2f) %.2f x %.2f\n", o.id.value, o.truth_vehicle.value,
                o.points_world.size(), o.box.center.x(), o.box.center.y(), o.box.length_m, o.box.width_m);
  ASSERT_EQ(objs.size(), 6u);
  std::vector<bool> seen(7, false);
  for (const auto& o : objs) {
    ASSERT_TRUE(o.truth_vehicle.valid());
    EXPECT_FALSE(seen[o.truth_vehicle.value]) << "vehicle split into two objects";
    seen[o.truth_vehicle.value] = true;
    EXPECT_TRUE(w.vehicles[o.truth_vehicle.value].box().contains(o.box.center)) << "object centre outside its vehicle";
  }
  int object_cells = 0;
  for (auto s : grid.cells) object_cells += s == CellState::kObject;
  EXPECT_GT(object_cells, 100);
}

TEST(Objects, OffRoadAndGroundPointsAreNotObjects) {
  // A road along x (y in +-3.2) and a building beside it: building hits are off the drivable space.
  RoadNetwork net;
  for (const double y : {-1.6, 1.6}) {
    Lane l;
    l.id = y < 0 ? "a_0" : "b_0";
    const double dir = y < 0 ? 1.0 : -1.0;
    l.shape = {{-100 * dir, y, 0}, {100 * dir, y, 0}};
    net.lanes.push_back(l);
  }
  net.buildings.push_back(Building{"wall", {{-30, 8}, {30, 8}, {30, 14}, {-30, 14}}, 12});
  net.min_xy = {-100, -20};
  net.max_xy = {100, 20};
  WorldSnapshot w;
  w.vehicles = {vehicle(0, VehicleClass::kCar, 0, -1.6, 0, 4.5, 1.8, 1.5)};
  auto scene = make_scene(net, w);
  auto lidar = Lidar::create(LidarConfig{}, 1, VehicleId{0});
  const PointCloud pc = lidar->scan(*scene, w.vehicles[0], Time{});
  int building = 0;
  for (const auto& t : pc.tags) building += t.kind == HitKind::kBuilding;
  ASSERT_GT(building, 1000);
  auto map = DrivableMap::build(net, 0.25);
  ASSERT_TRUE(map.ok());
  EXPECT_TRUE(map->drivable(0, 0));
  EXPECT_FALSE(map->drivable(0, 10));
  EXPECT_TRUE(ObjectExtractor(&*map, ExtractionConfig{}).extract(pc).empty());
  ExtractionConfig everywhere;
  everywhere.drivable_only = false;
  EXPECT_FALSE(ObjectExtractor(&*map, everywhere).extract(pc).empty()) << "the wall is an object off the drivable mask";
}

// On a road that climbs 10 m over 200 m the ground is the road's height, not one level: points just
// above the climbing surface are ground, a car-sized box on it is one object. A flat network gives a
// flat map (extraction then skips the per-point height look-up) with the same answer.
TEST(Objects, GroundFollowsTheRoadOnASlope) {
  auto road = [](double rise) {
    RoadNetwork net;
    Lane l;
    l.id = "up_0";
    for (double x = -100; x <= 100; x += 2) l.shape.emplace_back(x, 0, rise * (x + 100) / 200);  // a height per segment
    net.lanes.push_back(l);
    net.min_xy = {-110, -10};
    net.max_xy = {110, 10};
    return net;
  };
  for (const double rise : {0.0, 10.0}) {
    auto map = DrivableMap::build(road(rise), 0.25);
    ASSERT_TRUE(map.ok());
    EXPECT_EQ(map->flat(), rise == 0.0);
    auto surface = [&](double x) { return rise * (x + 100) / 200; };
    PointCloud pc;
    pc.sensor_pose.translation() = Eigen::Vector3d(0, 0, surface(0) + 2);
    for (double x = 20; x <= 40; x += 0.1)
      for (double y = -1.5; y <= 1.5; y += 0.5) pc.points_world.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(surface(x) + 0.05));
    const std::size_t ground_points = pc.points_world.size();
    pc.tags.assign(ground_points, HitTag{});
    const OrientedBox2 car{{30, 0}, 4.5, 1.8, 0};
    sample_box(car, 1.5, pc.points_world, pc.tags, 1);
    for (std::size_t i = ground_points; i < pc.points_world.size(); ++i) pc.points_world[i].z() += static_cast<float>(surface(30));
    ExtractionConfig c;
    c.min_azimuth_span_deg = 0;
    const auto objs = ObjectExtractor(&*map, c).extract(pc);
    ASSERT_EQ(objs.size(), 1u) << "rise " << rise;
    EXPECT_EQ(objs[0].truth_vehicle, VehicleId{1});
    EXPECT_NEAR(objs[0].box.center.x(), 30, 0.5);
  }
}

TEST(Objects, FitBox) {
  std::vector<Eigen::Vector3f> pts;
  std::vector<HitTag> tags;
  sample_box(OrientedBox2{{3, -2}, 6, 2, 0.7}, 2, pts, tags, 0);
  const OrientedBox2 b = fit_box(pts);
  EXPECT_NEAR(b.center.x(), 3, 0.05);
  EXPECT_NEAR(b.center.y(), -2, 0.05);
  EXPECT_NEAR(b.length_m, 6, 0.05);
  EXPECT_NEAR(b.width_m, 2, 0.05);
  EXPECT_NEAR(b.heading_rad, 0.7, 0.01);
}

// One LiDAR column (every point on one bearing from the sensor) is not an object: at grazing
// incidence it is a slice of a face that slides along it with the sensor. Two columns are.
TEST(Objects, ALoneLidarColumnIsNotAnObject) {
  PointCloud pc;
  const Eigen::Vector2d bearing = Eigen::Vector2d(60, -2.35).normalized();
  for (int k = 0; k < 8; ++k) {  // a column on a truck's side, 60 m ahead, 2.35 m to the right
    const Eigen::Vector2d p = bearing * (60.0 + 0.01 * k);
    pc.points_world.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(0.5 + 0.4 * k));
    pc.tags.push_back(HitTag{HitKind::kVehicle, VehicleId{0}});
  }
  ExtractionConfig c;
  c.min_azimuth_span_deg = 0.1;
  EXPECT_TRUE(ObjectExtractor(nullptr, c).extract(pc).empty());
  EXPECT_FALSE(spans_azimuth(pc.points_world, {0, 0}, 0.1 * kPi / 180));
  c.min_azimuth_span_deg = 0.0;
  EXPECT_EQ(ObjectExtractor(nullptr, c).extract(pc).size(), 1u);
  // A second column one 0.2 deg step on: an object.
  const double a = std::atan2(bearing.y(), bearing.x()) + 0.2 * kPi / 180;
  for (int k = 0; k < 8; ++k) {
    pc.points_world.emplace_back(static_cast<float>(60.2 * std::cos(a)), static_cast<float>(60.2 * std::sin(a)), static_cast<float>(0.5 + 0.4 * k));
    pc.tags.push_back(HitTag{HitKind::kVehicle, VehicleId{0}});
  }
  c.min_azimuth_span_deg = 0.1;
  EXPECT_EQ(ObjectExtractor(nullptr, c).extract(pc).size(), 1u);
  EXPECT_TRUE(spans_azimuth(pc.points_world, {0, 0}, 0.1 * kPi / 180));
  EXPECT_TRUE(spans_azimuth(pc.points_world, {0, 0}, 0.0));
}

// A face seen alone is widened into the body behind it. Of an L (a car's left side and the left part
// of its front, seen from 40 m ahead and 3.3 m to the left, as the oncoming collider sees the ego) the
// body is beyond the edge opposite the side, even with the fit 4 degrees off the car's heading, where
// the sensor's side of the box (it is almost on the box's axis) would put it toward the observer.
TEST(Objects, CompletesAnLShapeIntoTheBodyBehindIt) {
  std::vector<Eigen::Vector3f> pts;
  for (double x = -0.3; x <= 2.3; x += 0.5) pts.emplace_back(static_cast<float>(x), 0.95f, 1.0f);  // the side
  for (double y = 0.4; y <= 0.95; y += 0.05) pts.emplace_back(2.3f, static_cast<float>(y), 0.8f);  // the front
  OrientedBox2 fitted = fit_box(pts);
  fitted.heading_rad += 0.07;
  const Eigen::Vector2d sensor(42, 3.3);
  // Judged by the sensor's side of the tilted box, the body would lie toward the sensor (+y).
  ASSERT_GT((fitted.center - sensor).dot(Eigen::Vector2d(-std::sin(fitted.heading_rad), std::cos(fitted.heading_rad))), 0.0);
  const OrientedBox2 done = complete_box(fitted, pts, sensor, 1.5);
  EXPECT_EQ(done.width_m, 1.5);
  EXPECT_LT(done.center.y(), fitted.center.y() - 0.3);  // toward the car's centre (y = 0), away from its side
  // A lone line (the side alone) goes to the side away from the sensor.
  std::vector<Eigen::Vector3f> line(pts.begin(), pts.begin() + 6);
  const OrientedBox2 face = fit_box(line);
  EXPECT_LT(complete_box(face, line, {0, 10}, 1.5).center.y(), face.center.y());
  EXPECT_GT(complete_box(face, line, {0, -10}, 1.5).center.y(), face.center.y());
}

// A box truck 10 m long, its rear 6 m ahead of a car's roof LiDAR: only the rear face is in view. The
// face alone would be a 1.5 m deep object; taller than the car, it reaches 8 m (tall_min_length_m)
// away from the sensor, inside the truck. A car in the same place keeps its seen extent.
TEST(Objects, ATallRearFaceSeenAloneIsATrucksLength) {
  for (bool truck : {true, false}) {
    WorldSnapshot w;
    w.vehicles = {vehicle(0, VehicleClass::kCar, 0, 0, 0, 4.6, 1.9, 1.5),
                  truck ? vehicle(1, VehicleClass::kTruck, 2.3 + 6 + 5, 0, 0, 10, 2.5, 3.8)
                        : vehicle(1, VehicleClass::kCar, 2.3 + 6 + 2.3, 0, 0, 4.6, 1.9, 1.5)};
    const RoadNetwork net = plaza();
    auto scene = make_scene(net, w);
    auto lidar = Lidar::create(LidarConfig{}, 1, VehicleId{0});
    auto map = DrivableMap::build(net, 0.25);
    ASSERT_TRUE(map.ok());
    const auto objs = ObjectExtractor(&*map, ExtractionConfig{}).extract(lidar->scan(*scene, w.vehicles[0], Time{}));
    ASSERT_EQ(objs.size(), 1u) << truck;
    const OrientedBox2& b = objs[0].box;
    const double rear = w.vehicles[1].pose.x_m - w.vehicles[1].length_m / 2;
    EXPECT_NEAR(b.center.x() - b.length_m / 2, rear, 0.3) << truck;  // starts at the seen face
    if (truck) {
      EXPECT_NEAR(b.length_m, 8.0, 0.3);
      EXPECT_NEAR(b.width_m, 2.5, 0.3);
      EXPECT_NEAR(std::abs(std::cos(b.heading_rad)), 1.0, 0.01);  // along the truck
    } else {
      EXPECT_LT(std::max(b.length_m, b.width_m), 2.5);  // the car's rear and no more
    }
  }
}

TEST(Objects, ExtendsAlongTheLineOfSight) {
  // A face across the line of sight (length across it): the depth grows behind the face.
  OrientedBox2 face{{10, 0}, 2.5, 1.5, kPi / 2};
  OrientedBox2 b = extend_away_from_sensor(face, {0, 0}, 8.0);
  EXPECT_NEAR(b.center.x(), 10 + (8.0 - 1.5) / 2, 1e-9);
  EXPECT_NEAR(b.length_m, 8.0, 1e-9);
  EXPECT_NEAR(b.width_m, 2.5, 1e-9);
  EXPECT_NEAR(std::sin(b.heading_rad), 0.0, 1e-9);
  // Seen from the other side it grows the other way. An end and a bit of a side (an L, 2.5 x 2 m)
  // grows along the line of sight too.
  EXPECT_NEAR(extend_away_from_sensor(face, {20, 0}, 8.0).center.x(), 10 - (8.0 - 1.5) / 2, 1e-9);
  EXPECT_NEAR(extend_away_from_sensor(OrientedBox2{{0, 10}, 2.5, 2.0, 0.0}, {0, 0}, 8.0).center.y(), 13.0, 1e-9);
  // Longer than an end face (3 m): a side, whose unseen depth is the vehicle's width: left as it is,
  // whether seen across (the truck beside the sensor) or along.
  for (const OrientedBox2& side : {OrientedBox2{{0, 10}, 4.0, 1.5, 0.0}, OrientedBox2{{0, 10}, 4.0, 1.5, kPi / 2},
                                   OrientedBox2{{0, 10}, 9.0, 2.5, 0.0}})
    EXPECT_EQ(extend_away_from_sensor(side, {0, 0}, 8.0), side);
}

TEST(Objects, BadConfig) {
  ExtractionConfig c;
  c.cell_m = -0.4;
  auto s = validate(c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("perception.cell_m"), std::string::npos);
  c = ExtractionConfig{};
  c.min_points = 0;
  EXPECT_FALSE(validate(c).ok());
  c = ExtractionConfig{};
  c.min_azimuth_span_deg = -1;
  EXPECT_FALSE(validate(c).ok());
  EXPECT_FALSE(DrivableMap::build(plaza(), 0.0).ok());
}

// One vehicle, one object: a parked truck (12 x 2.5 x 3.5 m) and a car (4.5 x 1.8 x 1.5 m) seen from a
// car-roof HDL-64E (0.5 m above a 1.5 m roof, the runs' 0.4 deg azimuth step and the datasheet's) at
// 5..60 m from the sensor to the target's near side, bearings all around, headings relative to the
// line of sight from 30 to 150 deg: exactly one object, its centre within one cell + 0.5 m of the
// vehicle's and its heading within 10 deg. End-on views (0 deg: only the rear face is seen, a truck's
// length is then unknowable) must still give exactly one object. Measured: 1 of 896 views fails (a car
// at 60 m, 30 deg, 0.4 deg azimuth step: one object, centre 1.00 m off); asserted: at most 1%.
TEST(Objects, OneVehicleGivesOneObject) {
  const RoadNetwork net = plaza(120);
  auto map = DrivableMap::build(net, 0.25);
  ASSERT_TRUE(map.ok());
  const ExtractionConfig config;  // the runs' 0.4 m cells
  const ObjectExtractor ex(&*map, config);
  struct Body { const char* name; VehicleClass c; double L, W, H; };
  const Body bodies[] = {{"truck", VehicleClass::kTruck, 12, 2.5, 3.5}, {"car", VehicleClass::kCar, 4.5, 1.8, 1.5}};
  int cases = 0, failures = 0;
  for (double az_deg : {0.4, 0.0}) {
    LidarConfig lc;
    lc.azimuth_resolution_deg = az_deg;
    lc.mount_above_roof_m = 0.5;
    for (const Body& b : bodies)
      for (double gap : {5.0, 10.0, 15.0, 20.0, 30.0, 40.0, 50.0, 60.0})
        for (double bearing_deg : {0.0, 70.0, 155.0, 250.0})
          for (double rel_deg : {0.0, 30.0, 45.0, 60.0, 90.0, 120.0, 150.0}) {
            const double bearing = bearing_deg * kPi / 180, heading = bearing + rel_deg * kPi / 180;
            // Centre distance so that the target's near side is `gap` from the sensor (along the bearing).
            const double half_along = std::abs(std::cos(rel_deg * kPi / 180)) * b.L / 2 + std::abs(std::sin(rel_deg * kPi / 180)) * b.W / 2;
            const double d = gap + half_along;
            WorldSnapshot w;
            w.vehicles = {vehicle(0, VehicleClass::kCar, 0, 0, 0.3, 4.5, 1.8, 1.5),
                          vehicle(1, b.c, d * std::cos(bearing), d * std::sin(bearing), heading, b.L, b.W, b.H)};
            auto scene = make_scene(net, w);
            auto lidar = Lidar::create(lc, 3, VehicleId{0});
            ASSERT_TRUE(lidar.ok());
            const auto objs = ex.extract(lidar->scan(*scene, w.vehicles[0], Time{}));
            ++cases;
            const bool end_on = rel_deg == 0.0;
            bool ok = objs.size() == 1;
            double centre_err = -1, heading_err_deg = -1;
            if (ok) {
              centre_err = (objs[0].box.center - w.vehicles[1].pose.position()).norm();
              heading_err_deg = std::abs(wrap_angle(2 * (objs[0].box.heading_rad - heading))) / 2 * 180 / kPi;
              if (!end_on) ok = centre_err <= config.cell_m + 0.5 && heading_err_deg <= 10;
            }
            if (!ok) {
              ++failures;
              std::printf("%s az %.1f gap %4.0f m bearing %3.0f rel heading %3.0f: %zu objects, centre error %.2f m, heading error %.1f deg\n",
                          b.name, az_deg, gap, bearing_deg, rel_deg, objs.size(), centre_err, heading_err_deg);
            }
          }
  }
  std::printf("%d of %d views failed\n", failures, cases);
  EXPECT_LE(failures, cases / 100);
}

// Two cars side by side (parallel, `gap` between their sides) stay two objects, seen from a car roof at
// 5..60 m, bearings all around, headings relative to the line of sight 0..150 deg. Measured: 2.0 m gap
// never merges; the 1.5 m of adjacent lanes merges in 4 of 144 views (at 5 m and at 60 m: a piece of
// the far car next to the near car's end joins it); below 1 m most views merge. Asserted: none at
// 2 m, at most 5% at 1.5 m; narrower gaps are printed.
TEST(Objects, CarsSideBySideStayTwoObjects) {
  const RoadNetwork net = plaza(120);
  auto map = DrivableMap::build(net, 0.25);
  ASSERT_TRUE(map.ok());
  const ObjectExtractor ex(&*map, ExtractionConfig{});
  LidarConfig lc;
  lc.azimuth_resolution_deg = 0.4;
  lc.mount_above_roof_m = 0.5;
  for (double gap : {0.4, 0.8, 1.0, 1.5, 2.0}) {
    int cases = 0, merged = 0;
    for (double dist : {5.0, 10.0, 20.0, 30.0, 45.0, 60.0})
      for (double bearing_deg : {0.0, 70.0, 155.0, 250.0})
        for (double rel_deg : {0.0, 30.0, 60.0, 90.0, 120.0, 150.0}) {
          const double bearing = bearing_deg * kPi / 180, heading = bearing + rel_deg * kPi / 180;
          // The pair's midpoint `dist` + 4 m from the sensor; the cars' centres 1.8 + gap apart across heading.
          const Eigen::Vector2d mid = (dist + 4.0) * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
          const Eigen::Vector2d lat = (1.8 + gap) / 2 * Eigen::Vector2d(-std::sin(heading), std::cos(heading));
          WorldSnapshot w;
          w.vehicles = {vehicle(0, VehicleClass::kCar, 0, 0, 0.3, 4.5, 1.8, 1.5),
                        vehicle(1, VehicleClass::kCar, (mid + lat).x(), (mid + lat).y(), heading, 4.5, 1.8, 1.5),
                        vehicle(2, VehicleClass::kCar, (mid - lat).x(), (mid - lat).y(), heading, 4.5, 1.8, 1.5)};
          auto scene = make_scene(net, w);
          auto lidar = Lidar::create(lc, 3, VehicleId{0});
          ASSERT_TRUE(lidar.ok());
          const auto objs = ex.extract(lidar->scan(*scene, w.vehicles[0], Time{}));
          // Merged: one object holds at least 5 points of each car.
          bool both = false;
          for (const auto& o : objs) {
            int n1 = 0, n2 = 0;
            for (const auto& p : o.points_world) {
              n1 += w.vehicles[1].box().contains(p.head<2>().cast<double>());
              n2 += w.vehicles[2].box().contains(p.head<2>().cast<double>());
            }
            both = both || (n1 >= 5 && n2 >= 5);
          }
          ++cases;
          if (both) {
            ++merged;
            if (gap >= 1.5) std::printf("  gap %.1f dist %.0f bearing %.0f rel %.0f: one object on both cars\n", gap, dist, bearing_deg, rel_deg);
          }
        }
    std::printf("side gap %.1f m: %d of %d views merged the two cars\n", gap, merged, cases);
    if (gap >= 2.0) {
      EXPECT_EQ(merged, 0);
    } else if (gap >= 1.5) {
      EXPECT_LE(merged, cases / 20);
    }
  }
}

}  // namespace
}  // namespace autocast::perception
