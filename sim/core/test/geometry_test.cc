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

// The guarded threshold tests answer as box_distance does, for random boxes and gaps (the guard only
// skips the distance where it is certainly beyond the gap), and either side of the distance where the
// bound is tight: two 2 x 2 boxes turned 45 degrees, corner to corner, 10 - 2 sqrt 2 m apart.
TEST(Geometry, ThresholdTestsAgreeWithBoxDistance) {
  RngStream rng(3, "box-bound");
  int within = 0;
  for (int i = 0; i < 2000; ++i) {
    const OrientedBox2 a{{rng.uniform(-20, 20), rng.uniform(-20, 20)}, rng.uniform(0.5, 12), rng.uniform(0.5, 3), rng.uniform(-kPi, kPi)};
    const OrientedBox2 b{{rng.uniform(-20, 20), rng.uniform(-20, 20)}, rng.uniform(0.5, 12), rng.uniform(0.5, 3), rng.uniform(-kPi, kPi)};
    const double gap = rng.uniform(0, 10), d = box_distance(a, b);
    ASSERT_EQ(boxes_within(a, b, gap), d <= gap) << i;
    ASSERT_EQ(boxes_nearer_than(a, b, gap), d < gap) << i;
    within += d <= gap;
  }
  EXPECT_GT(within, 200);
  EXPECT_LT(within, 1800);
  const OrientedBox2 a{{0, 0}, 2, 2, kPi / 4}, c{{10, 0}, 2, 2, kPi / 4};
  const double d = box_distance(a, c);
  EXPECT_NEAR(d, 10 - 2 * std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(boxes_within(a, c, d + 1e-9));
  EXPECT_FALSE(boxes_within(a, c, d - 1e-9));
  EXPECT_TRUE(boxes_nearer_than(a, c, d + 1e-9));
  EXPECT_FALSE(boxes_nearer_than(a, c, d - 1e-9));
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
