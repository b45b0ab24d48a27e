#include "sim/core/geometry.h"

#include <gtest/gtest.h>

#include "sim/core/rng.h"
#include "sim/core/trajectory.h"

namespace autocast {
namespace {

TEST(Geometry, WrapAngle) {
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(kPi), kPi, 1e-12);
}

TEST(Geometry, PoseRoundTrip) {
  Pose2 p{10, 5, kPi / 2};
  const Eigen::Vector2d w = p.to_world({2, 0});
  EXPECT_NEAR(w.x(), 10, 1e-12);
  EXPECT_NEAR(w.y(), 7, 1e-12);
  EXPECT_TRUE(p.to_body(w).isApprox(Eigen::Vector2d(2, 0)));
}

TEST(Geometry, BoxIntersectionAndDistance) {
  OrientedBox2 a{{0, 0}, 4, 2, 0};
  OrientedBox2 b{{7, 0}, 4, 2, 0};
  EXPECT_FALSE(boxes_intersect(a, b));
  EXPECT_NEAR(box_distance(a, b), 3.0, 1e-12);
  b.center = {3.9, 0};
  EXPECT_TRUE(boxes_intersect(a, b));
  EXPECT_EQ(box_distance(a, b), 0.0);
  // Rotated 45 degrees, corner pointing at a: corner at x = 5 - sqrt(2) (half-diagonal of a 2x2 box).
  OrientedBox2 c{{5, 0}, 2, 2, kPi / 4};
  EXPECT_NEAR(box_distance(a, c), 5 - std::sqrt(2.0) - 2, 1e-12);
}

// The cheap bound never exceeds the distance (callers skip box_distance on it), and it is exact for
// two discs' worth of boxes lined up corner to corner: a 2 x 2 box's corner at half its diagonal.
TEST(Geometry, BoxDistanceLowerBoundNeverExceedsTheDistance) {
  RngStream rng(3, "box-bound");
  for (int i = 0; i < 2000; ++i) {
    const OrientedBox2 a{{rng.uniform(-20, 20), rng.uniform(-20, 20)}, rng.uniform(0.5, 12), rng.uniform(0.5, 3), rng.uniform(-kPi, kPi)};
    const OrientedBox2 b{{rng.uniform(-20, 20), rng.uniform(-20, 20)}, rng.uniform(0.5, 12), rng.uniform(0.5, 3), rng.uniform(-kPi, kPi)};
    ASSERT_LE(box_distance_lower_bound(a, b), box_distance(a, b) + 1e-12) << i;
  }
  const OrientedBox2 a{{0, 0}, 2, 2, kPi / 4}, c{{10, 0}, 2, 2, kPi / 4};
  EXPECT_NEAR(box_distance_lower_bound(a, c), box_distance(a, c), 1e-12);
}

TEST(Trajectory, InterpolatesAndClamps) {
  Trajectory t;
  t.waypoints = {{Pose2{0, 0, 0}, Time::from_seconds(1), 10}, {Pose2{10, 0, 0}, Time::from_seconds(2), 10}};
  EXPECT_NEAR(t.at(Time::from_seconds(1.5)).x_m, 5, 1e-9);
  EXPECT_NEAR(t.at(Time::from_seconds(0)).x_m, 0, 1e-9);
  EXPECT_NEAR(t.at(Time::from_seconds(9)).x_m, 10, 1e-9);
}

}  // namespace
}  // namespace autocast
