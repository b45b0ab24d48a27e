#include "perception/tracking.h"

#include <cmath>

#include <gtest/gtest.h>

#include "perception/lidar.h"
#include "perception/objects.h"
#include "perception/test/test_util.h"
#include "sim/core/rng.h"

namespace autocast::perception {
namespace {

DetectedObject det_at(const Eigen::Vector2d& c) {
  DetectedObject d;
  d.box = OrientedBox2{c, 4.5, 1.8, 0.0};
  return d;
}

struct CvCase {
  double vx, vy;
};

class ConstantVelocity : public ::testing::TestWithParam<CvCase> {};

// Constant-velocity target, measured at 10 Hz with 5 cm Gaussian centre noise (about a quarter-metre
// cell's quantisation): the velocity error after one second is below 0.2 m/s for every one of 50 seeds.
TEST_P(ConstantVelocity, VelocityErrorBelow02AfterOneSecond) {
  const Eigen::Vector2d v(GetParam().vx, GetParam().vy);
  Tracker tracker;
  double worst = 0;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    RngStream rng(seed);
    TrackerState st;
    const Eigen::Vector2d p0(10, -5);
    for (int k = 0; k <= 10; ++k) {
      const double t = 0.1 * k;
      const Eigen::Vector2d z = p0 + v * t + Eigen::Vector2d(rng.normal(0, 0.05), rng.normal(0, 0.05));
      tracker.update(st, {det_at(z)}, Time::from_ms(100 * k));
    }
    ASSERT_EQ(st.tracks.size(), 1u);
    EXPECT_EQ(st.tracks[0].id, TrackId{0});
    EXPECT_EQ(st.tracks[0].hits, 11);
    worst = std::max(worst, (st.tracks[0].velocity_mps - v).norm());
  }
  EXPECT_LT(worst, 0.2) << "worst velocity error over 50 seeds";
}

INSTANTIATE_TEST_SUITE_P(Speeds, ConstantVelocity,
                         ::testing::Values(CvCase{0, 0}, CvCase{5, 0}, CvCase{0, -8}, CvCase{10, 10}, CvCase{-15, 3}));

TEST(Tracker, StableIdsAndDropAfterMisses) {
  Tracker tracker;
  TrackerState st;
  for (int k = 0; k < 10; ++k) {
    const double t = 0.1 * k;
    std::vector<DetectedObject> d = {det_at({0 + 10 * t, 0}), det_at({0, 20 - 5 * t})};
    if (k % 2) std::swap(d[0], d[1]);  // detection order must not matter
    tracker.update(st, d, Time::from_ms(100 * k));
  }
  ASSERT_EQ(st.tracks.size(), 2u);
  for (const auto& tr : st.tracks) {
    if (tr.id == TrackId{0}) {
      EXPECT_NEAR(tr.velocity_mps.x(), 10, 0.3);
    } else {
      EXPECT_NEAR(tr.velocity_mps.y(), -5, 0.3);
    }
    EXPECT_TRUE(tr.id == TrackId{0} || tr.id == TrackId{1});
  }
  // Target 1 vanishes: kept for max_missed_frames, then dropped; a new object gets a fresh id.
  for (int k = 10; k < 15; ++k) tracker.update(st, {det_at({10 * 0.1 * k, 0})}, Time::from_ms(100 * k));
  ASSERT_EQ(st.tracks.size(), 1u);
  EXPECT_EQ(st.tracks[0].id, TrackId{0});
  tracker.update(st, {det_at({15, 0}), det_at({-30, -30})}, Time::from_ms(1500));
  ASSERT_EQ(st.tracks.size(), 2u);
  EXPECT_EQ(st.tracks[1].id, TrackId{2});
  EXPECT_NEAR(st.tracks[0].heading_rad, 0.0, 0.05);
}

// End to end: a car driving at 10 m/s past the sensor, scanned, extracted and tracked at 10 Hz.
// The visible part of the car changes with the viewpoint, so the tolerance is wider: 0.5 m/s.
TEST(Tracker, LidarTrackOfPassingCar) {
  using testing::vehicle;
  const RoadNetwork net = testing::plaza();
  auto scene = Scene::build(net);
  ASSERT_TRUE(scene.ok());
  auto map = DrivableMap::build(net, 0.25);
  ObjectExtractor ex(&*map, ExtractionConfig{});
  auto lidar = Lidar::create(LidarConfig{}, 1, VehicleId{0});
  Tracker tracker;
  TrackerState st;
  const VehicleState self = vehicle(0, VehicleClass::kCar, 0, 0, 0, 4.5, 1.8, 1.5);
  for (int k = 0; k <= 10; ++k) {
    WorldSnapshot w;
    w.time = Time::from_ms(100 * k);
    w.vehicles = {self, vehicle(1, VehicleClass::kCar, -15 + 1.0 * k, 8, 0, 4.5, 1.8, 1.5)};
    ASSERT_TRUE((*scene)->update(w).ok());
    tracker.update(st, ex.extract(lidar->scan(**scene, self, w.time)), w.time);
  }
  ASSERT_EQ(st.tracks.size(), 1u);
  std::printf("tracked velocity (%.3f, %.3f) m/s, truth (10, 0)\n", st.tracks[0].velocity_mps.x(), st.tracks[0].velocity_mps.y());
  EXPECT_LT((st.tracks[0].velocity_mps - Eigen::Vector2d(10, 0)).norm(), 0.5);
  EXPECT_EQ(st.tracks[0].truth_vehicle, VehicleId{1});
}

}  // namespace
}  // namespace autocast::perception
