#include "perception/lidar.h"

#include <cmath>

#include <gtest/gtest.h>

#include "perception/test/test_util.h"
#include "sim/core/rng.h"

namespace autocast::perception {
namespace {

using testing::make_scene;
using testing::plaza;
using testing::vehicle;

LidarConfig quiet(std::string model = "HDL-64E") {
  LidarConfig c;
  c.model = std::move(model);
  c.range_noise_m = 0.0;
  return c;
}

// A pole-like sensor carrier (pedestrian class, 0.2 m footprint) so its own body blocks almost nothing.
VehicleState carrier(int id = 100, double x = 0, double y = 0) {
  return vehicle(id, VehicleClass::kPedestrian, x, y, 0, 0.2, 0.2, 1.5);
}

int count_on(const PointCloud& pc, VehicleId v) {
  int n = 0;
  for (const auto& t : pc.tags) n += t.kind == HitKind::kVehicle && t.vehicle == v;
  return n;
}

TEST(Lidar, BeamTables) {
  struct Case { const char* model; int beams; int columns; double range; };
  for (const Case c : {Case{"HDL-64E", 64, 2083, 120}, Case{"VLP-32C", 32, 1800, 200}, Case{"VLP-16", 16, 1800, 100},
                       Case{"HDL-32E", 32, 2250, 100}}) {
    auto l = Lidar::create(quiet(c.model), 1, VehicleId{0});
    ASSERT_TRUE(l.ok()) << c.model;
    EXPECT_EQ(l->beams(), c.beams) << c.model;
    EXPECT_EQ(l->columns(), c.columns) << c.model;
    EXPECT_DOUBLE_EQ(l->max_range_m(), c.range) << c.model;
  }
  LidarConfig twenty = quiet();
  twenty.rotation_hz = 20;  // same firing rate: half the columns
  EXPECT_EQ(Lidar::create(twenty, 1, VehicleId{0})->columns(), 1042);
  LidarConfig custom = quiet("custom");
  custom.custom_elevations_deg = {-10, 0, 5};
  custom.azimuth_resolution_deg = 1.0;
  auto l = Lidar::create(custom, 1, VehicleId{0});
  ASSERT_TRUE(l.ok());
  EXPECT_EQ(l->rays_per_frame(), 3u * 360u);
}

struct BadCase {
  const char* name;
  LidarConfig config;
  const char* expect;
};

LidarConfig with(auto f) {
  LidarConfig c;
  f(c);
  return c;
}

class LidarBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(LidarBadInput, ClearError) {
  auto l = Lidar::create(GetParam().config, 1, VehicleId{0});
  ASSERT_FALSE(l.ok());
  EXPECT_NE(l.error().message.find(GetParam().expect), std::string::npos) << l.error().message;
}

INSTANTIATE_TEST_SUITE_P(Lidar, LidarBadInput, ::testing::Values(
    BadCase{"unknown_model", with([](LidarConfig& c) { c.model = "HDL-128"; }), "unknown sensor model 'HDL-128'"},
    BadCase{"zero_beams", with([](LidarConfig& c) { c.model = "custom"; }), "zero beams"},
    BadCase{"bad_elevation", with([](LidarConfig& c) { c.model = "custom"; c.custom_elevations_deg = {0, 95}; }), "[-90, 90]"},
    BadCase{"negative_range", with([](LidarConfig& c) { c.max_range_m = -5; }), "lidar.max_range_m: -5"},
    BadCase{"zero_rotation", with([](LidarConfig& c) { c.rotation_hz = 0; }), "lidar.rotation_hz"},
    BadCase{"dropout_one", with([](LidarConfig& c) { c.dropout = 1.0; }), "lidar.dropout"},
    BadCase{"negative_noise", with([](LidarConfig& c) { c.range_noise_m = -0.1; }), "lidar.range_noise_m"}),
    [](const auto& info) { return std::string(info.param.name); });

// Does the segment from o to p pass through the axis-aligned (in the box frame) 3-D box of v?
bool segment_through(const Eigen::Vector3d& o, const Eigen::Vector3d& p, const VehicleState& v) {
  const Eigen::Vector2d f(std::cos(v.pose.heading_rad), std::sin(v.pose.heading_rad)), l(-f.y(), f.x());
  const Eigen::Vector2d rel = o.head<2>() - v.pose.position();
  const Eigen::Vector3d d = p - o;
  const double org[3] = {rel.dot(f), rel.dot(l), o.z() - v.z_m - v.height_m / 2};
  const double dir[3] = {d.head<2>().dot(f), d.head<2>().dot(l), d.z()};
  const double half[3] = {v.length_m / 2, v.width_m / 2, v.height_m / 2};
  double t0 = 0, t1 = 1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-12) {
      if (std::abs(org[a]) > half[a]) return false;
      continue;
    }
    double u = (-half[a] - org[a]) / dir[a], w = (half[a] - org[a]) / dir[a];
    if (u > w) std::swap(u, w);
    t0 = std::max(t0, u);
    t1 = std::min(t1, w);
    if (t0 > t1) return false;
  }
  return true;
}

// Property: a car whose whole bounding box lies in the shadow of a taller box (a bus prototype, exact
// box) gets no point, over random placements (fixed seed); without the occluder it does get points.
TEST(Lidar, BoxBehindTallerBoxGetsNoPoints) {
  RngStream rng(20260613);
  auto base = Scene::build(plaza());
  ASSERT_TRUE(base.ok());
  Scene& scene = **base;
  auto lidar = Lidar::create(quiet(), 42, VehicleId{100});
  ASSERT_TRUE(lidar.ok());
  const VehicleState self = carrier();
  const Eigen::Vector3d s = lidar->sensor_pose(self).translation();
  int accepted = 0;
  for (int attempt = 0; attempt < 4000 && accepted < 60; ++attempt) {
    const double az = rng.uniform(-kPi, kPi), d1 = rng.uniform(6, 20), d2 = d1 + rng.uniform(5, 20);
    const Eigen::Vector2d u(std::cos(az), std::sin(az));
    VehicleState occ = vehicle(1, VehicleClass::kBus, d1 * u.x(), d1 * u.y(), az + kPi / 2 + rng.uniform(-0.3, 0.3),
                               rng.uniform(9, 13), 2.5, rng.uniform(3.2, 4.0));
    const double lat = rng.uniform(-1.0, 1.0);
    VehicleState tgt = vehicle(2, VehicleClass::kCar, d2 * u.x() - lat * u.y(), d2 * u.y() + lat * u.x(),
                               rng.uniform(-kPi, kPi), 4.5, 1.8, 1.5);
    OrientedBox2 grown = occ.box();
    grown.length_m += 1;
    grown.width_m += 1;
    if (boxes_intersect(grown, tgt.box())) continue;
    bool hidden = true;
    for (const auto& c : tgt.box().corners())
      for (double z : {0.0, tgt.height_m})
        hidden = hidden && segment_through(s, Eigen::Vector3d(c.x(), c.y(), z), occ);
    if (!hidden) continue;
    ++accepted;
    WorldSnapshot w;
    w.vehicles = {occ, tgt, self};
    ASSERT_TRUE(scene.update(w).ok());
    const PointCloud pc = lidar->scan(scene, self, Time{});
    EXPECT_EQ(count_on(pc, VehicleId{2}), 0) << "attempt " << attempt;
    EXPECT_GT(count_on(pc, VehicleId{1}), 0);
    w.vehicles = {tgt, self};
    ASSERT_TRUE(scene.update(w).ok());
    EXPECT_GT(count_on(lidar->scan(scene, self, Time{}), VehicleId{2}), 0) << "target must be visible without occluder";
  }
  EXPECT_GE(accepted, 40) << "too few hidden placements sampled";
}

// Points on a car-sized box broadside at distance d. Prediction from the beam geometry: for every
// column whose azimuth crosses the near face, the beams whose elevation lies between the face's
// bottom edge and the top face's far edge as seen from the sensor. Tolerance: 3% or 4 points (edge
// rays grazing a corner). The far-field product columns(d) x beams(d) must match within 20%.
TEST(Lidar, PointsOnCarFollowBeamSpacing) {
  const double L = 4.5, W = 1.8, H = 1.5;
  auto lidar = Lidar::create(quiet(), 1, VehicleId{100});
  ASSERT_TRUE(lidar.ok());
  const VehicleState self = carrier();
  const double hs = lidar->sensor_pose(self).translation().z();
  const double res = 2 * kPi / lidar->columns();
  auto base = Scene::build(plaza());
  ASSERT_TRUE(base.ok());
  int previous = 1 << 30;
  for (double d : {6.0, 10.0, 20.0, 40.0, 60.0}) {
    WorldSnapshot w;
    w.vehicles = {vehicle(1, VehicleClass::kBus, d, 0, kPi / 2, L, W, H), self};
    ASSERT_TRUE((*base)->update(w).ok());
    const int n = count_on(lidar->scan(**base, self, Time{}), VehicleId{1});
    const double df = d - W / 2;  // near face
    const BeamTable table = *beam_table(quiet());
    std::vector<double> el;
    for (double e : table.elevations_deg) el.push_back(e * kPi / 180);
    int predicted = 0;
    for (int c = 0; c < lidar->columns(); ++c) {
      const double a = wrap_angle(c * res);
      if (std::abs(a) >= kPi / 2 || std::abs(df * std::tan(a)) > L / 2) continue;
      const double r_near = df / std::cos(a), r_far = (df + W) / std::cos(a);
      const double lo = std::atan2(-hs, r_near), hi = std::atan2(H - hs, r_far);
      for (double e : el) predicted += e >= lo && e <= hi;
    }
    EXPECT_NEAR(n, predicted, std::max(4.0, 0.03 * predicted)) << "distance " << d;
    const double cols = 2 * std::atan(L / 2 / df) / res;
    int beams = 0;
    for (double e : el) beams += e >= std::atan2(-hs, df) && e <= std::atan2(H - hs, df + W);
    EXPECT_NEAR(n, cols * beams, 0.2 * cols * beams) << "far-field estimate at " << d;
    EXPECT_LT(n, previous);
    previous = n;
    std::printf("d=%5.1f m: %5d points (beam-geometry prediction %5d, columns %.1f x beams %d)\n", d, n, predicted, cols, beams);
  }
}

TEST(Lidar, DeterministicAndThreadCountIndependent) {
  RoadNetwork net = plaza();
  WorldSnapshot w;
  RngStream rng(3);
  for (int i = 0; i < 12; ++i)
    w.vehicles.push_back(vehicle(i, VehicleClass::kCar, rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(-3, 3), 4.5, 1.8, 1.5));
  auto scene = make_scene(net, w);
  auto run = [&](int threads) {
    std::vector<Lidar> lidars;
    for (int i = 0; i < 4; ++i) lidars.push_back(*Lidar::create(LidarConfig{}, 99, VehicleId{i}));
    std::vector<Lidar*> ptrs;
    for (auto& l : lidars) ptrs.push_back(&l);
    std::vector<PointCloud> out;
    for (int frame = 0; frame < 2; ++frame) {
      auto f = scan_all(*scene, ptrs, w, threads);
      out.insert(out.end(), f.begin(), f.end());
    }
    return out;
  };
  const auto a = run(1), b = run(2);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].points_world, b[i].points_world);
    EXPECT_EQ(a[i].tags, b[i].tags);
    EXPECT_GT(a[i].points_world.size(), 10000u);
  }
  EXPECT_NE(a[0].points_world, a[4].points_world) << "the noise stream advances between frames";
}

TEST(Lidar, RangeNoiseAndDropoutStatistics) {
  auto scene = make_scene(plaza(), {});
  const VehicleState self = carrier();
  LidarConfig c;
  c.range_noise_m = 0.05;
  auto lidar = Lidar::create(c, 5, self.id);
  const PointCloud pc = lidar->scan(*scene, self, Time{});
  // Ground returns: the true range along each ray is hs / -sin(el); the residual is the noise.
  double sum = 0, sum2 = 0;
  int n = 0;
  const Eigen::Vector3d origin = pc.sensor_pose.translation();
  for (std::size_t i = 0; i < pc.points_world.size(); ++i) {
    const Eigen::Vector3d p = pc.points_world[i].cast<double>() - origin;  // the sensor frame turned by the heading
    const double s = -p.z() / p.norm();  // -sin(elevation): exact, noise moves the point along its ray
    if (s < 0.05 || pc.tags[i].kind != HitKind::kGround) continue;
    // True range hs / s; the noisy point sits at z = hs - s (hs / s + dr) = -s dr above the ground.
    const double dr = -pc.points_world[i].z() / s;
    sum += dr;
    sum2 += dr * dr;
    ++n;
  }
  ASSERT_GT(n, 50000);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(sd, 0.05, 0.05 * 0.05) << "sigma within 5% over " << n << " returns";

  LidarConfig d = quiet();
  d.dropout = 0.3;
  auto with_drop = Lidar::create(d, 5, self.id);
  auto without = Lidar::create(quiet(), 5, self.id);
  const double kept = static_cast<double>(with_drop->scan(*scene, self, Time{}).points_world.size()) /
                      static_cast<double>(without->scan(*scene, self, Time{}).points_world.size());
  EXPECT_NEAR(kept, 0.7, 0.01);
}

TEST(Lidar, TagsMatchGeometryAndOwnBodyIsSkipped) {
  WorldSnapshot w;
  w.vehicles = {vehicle(0, VehicleClass::kCar, 0, 0, 0.3, 4.5, 1.8, 1.5), vehicle(1, VehicleClass::kTruck, 15, 4, 1.0, 10, 2.5, 3.5),
                vehicle(2, VehicleClass::kBicycle, -8, -3, 2.0, 1.6, 0.65, 1.7)};
  auto scene = make_scene(plaza(), w);
  auto lidar = Lidar::create(quiet(), 1, VehicleId{0});
  const PointCloud pc = lidar->scan(*scene, w.vehicles[0], Time{});
  EXPECT_EQ(count_on(pc, VehicleId{0}), 0);
  for (int v : {1, 2}) {
    EXPECT_GT(count_on(pc, VehicleId{v}), 20);
    OrientedBox2 b = w.vehicles[v].box();
    b.length_m += 0.01;
    b.width_m += 0.01;
    for (std::size_t i = 0; i < pc.tags.size(); ++i)
      if (pc.tags[i].kind == HitKind::kVehicle && pc.tags[i].vehicle == VehicleId{v}) {
        EXPECT_TRUE(b.contains(pc.points_world[i].head<2>().cast<double>()));
        EXPECT_LE(pc.points_world[i].z(), w.vehicles[v].height_m + 1e-3);
      }
  }
  EXPECT_EQ(pc.points_world.size(), pc.tags.size());
  EXPECT_EQ(pc.rays_cast, lidar->rays_per_frame());
}

// Ten cars at seeded random places on the plaza.
WorldSnapshot ten_random_cars(std::uint64_t seed) {
  WorldSnapshot w;
  RngStream place(seed);
  for (int i = 0; i < 10; ++i)
    w.vehicles.push_back(vehicle(i, VehicleClass::kCar, place.uniform(-30, 30), place.uniform(-30, 30), place.uniform(-3, 3), 4.5, 1.8, 1.5));
  return w;
}

// The frame's returns as the whole frame's rays traced at once give them (make_rays, Scene::trace),
// in ray order: each hit on anything but the own body, at the range `range_of(t)` makes of its hit
// distance, kept when that range is within [min_range, max_range].
template <class RangeOf>
void reference_returns(const Lidar& lidar, const Scene& scene, const VehicleState& self, const LidarConfig& c, RangeOf range_of,
                       std::vector<Eigen::Vector3f>& points, std::vector<HitTag>& tags) {
  std::vector<Ray> rays;
  lidar.make_rays(self, rays);
  std::vector<Hit> hits(rays.size());
  scene.trace(rays, hits, c.trace);
  points.clear();
  tags.clear();
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Hit& h = hits[i];
    if (!h.hit || (h.tag.kind == HitKind::kVehicle && h.tag.vehicle == self.id)) continue;
    const float r = range_of(h.t);
    if (r < c.min_range_m || r > lidar.max_range_m()) continue;
    points.push_back(rays[i].origin + rays[i].dir * r);
    tags.push_back(h.tag);
  }
}

// scan() traces a frame a chunk of rays at a time; its returns must be those of the whole frame's
// rays traced at once (make_rays, Scene::trace), in ray order: a hit on anything but the own body,
// within range. Several frames, so the reused scratch and cloud cannot carry anything over.
TEST(Lidar, ChunkedScanEqualsTheWholeFrameTracedAtOnce) {
  const WorldSnapshot w = ten_random_cars(8);
  auto scene = make_scene(plaza(), w);
  LidarConfig c = quiet();
  auto lidar = Lidar::create(c, 2, VehicleId{0});
  ASSERT_GT(lidar->rays_per_frame(), 10000u);
  PointCloud pc;
  std::vector<Eigen::Vector3f> points;
  std::vector<HitTag> tags;
  for (int frame = 0; frame < 3; ++frame) {
    const VehicleState& self = w.vehicles[static_cast<std::size_t>(frame)];
    auto frame_lidar = Lidar::create(c, 2, self.id);
    frame_lidar->scan(*scene, self, Time::from_ms(100 * frame), pc);
    reference_returns(*frame_lidar, *scene, self, c, [](float t) { return t; }, points, tags);
    ASSERT_GT(points.size(), 10000u);
    EXPECT_EQ(pc.points_world, points) << "frame " << frame;
    EXPECT_EQ(pc.tags, tags) << "frame " << frame;
  }
}

// With range noise: the cloud is trace() of the frame's rays, each return (in ray order) moved along
// its ray by sigma times the next ziggurat_normal() of the sensor's stream (run seed, "lidar", vehicle),
// then kept when within [min_range, max_range]; two frames, so the stream carries over.
TEST(Lidar, NoisyScanIsTheStreamsDrawsInRayOrder) {
  const WorldSnapshot w = ten_random_cars(9);
  auto scene = make_scene(plaza(), w);
  LidarConfig c;
  c.range_noise_m = 0.3;  // large enough that some returns leave [min_range, max_range]
  c.min_range_m = 3.0;
  const VehicleState& self = w.vehicles[4];
  auto lidar = Lidar::create(c, 5, self.id);
  RngStream noise(5, "lidar", static_cast<std::uint64_t>(self.id.value));
  std::vector<Eigen::Vector3f> points;
  std::vector<HitTag> tags;
  for (int frame = 0; frame < 2; ++frame) {
    const PointCloud pc = lidar->scan(*scene, self, Time::from_ms(100 * frame));
    reference_returns(*lidar, *scene, self, c, [&](float t) { return t + static_cast<float>(c.range_noise_m * noise.ziggurat_normal()); },
                      points, tags);
    ASSERT_GT(points.size(), 10000u);
    EXPECT_EQ(pc.points_world, points) << "frame " << frame;
    EXPECT_EQ(pc.tags, tags) << "frame " << frame;
  }
}

// A sensor that takes over another's scratch (a fleet slot changing hands) scans exactly as a fresh
// one, whether the new body matches the old one's (the own-body mask is kept) or not (it is re-cast).
TEST(Lidar, ReusedScratchScansAsAFreshSensor) {
  WorldSnapshot w;
  w.vehicles = {vehicle(0, VehicleClass::kCar, 0, 0, 0.3, 4.5, 1.8, 1.5), vehicle(1, VehicleClass::kTruck, 15, 4, 1.0, 10, 2.5, 3.5),
                vehicle(2, VehicleClass::kCar, -8, -3, 2.0, 4.5, 1.8, 1.5)};
  auto scene = make_scene(plaza(), w);
  for (std::size_t next : {2u, 1u}) {  // same body as vehicle 0's, then a truck's
    auto previous = Lidar::create(LidarConfig{}, 4, VehicleId{0});
    previous->scan(*scene, w.vehicles[0], Time{});
    auto reused = Lidar::create(LidarConfig{}, 4, w.vehicles[next].id);
    reused->reuse_scratch(std::move(*previous));
    auto fresh = Lidar::create(LidarConfig{}, 4, w.vehicles[next].id);
    for (int frame = 0; frame < 2; ++frame) {
      const PointCloud a = reused->scan(*scene, w.vehicles[next], Time::from_ms(100 * frame));
      const PointCloud b = fresh->scan(*scene, w.vehicles[next], Time::from_ms(100 * frame));
      ASSERT_GT(a.points_world.size(), 10000u);
      EXPECT_EQ(a.points_world, b.points_world) << "vehicle " << next << " frame " << frame;
      EXPECT_EQ(a.tags, b.tags);
    }
  }
}

}  // namespace
}  // namespace autocast::perception
