// Visible-area polygons: the map-frame area a sensor sees, cut at the nearest vehicle hit.
#include "perception/visible_area.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace autocast::perception {
namespace {

TEST(VisibleArea, StopsAtTheNearestVehicleHitAndReachesTheRangeElsewhere) {
  PointCloud cloud;
  cloud.sensor_pose.translation() = Eigen::Vector3d(5, 5, 1.8);
  // A vehicle face 10 m east, ground returns 4 m north (the road never blocks).
  cloud.points_world = {{15.0f, 5.0f, 1.0f}, {5.0f, 9.0f, 0.0f}};
  cloud.tags = {{HitKind::kVehicle, VehicleId{1}}, {HitKind::kGround, {}}};
  const auto poly = visible_area(cloud, 50.0, 360);
  ASSERT_EQ(poly.size(), 360u);
  const Eigen::Vector2d sensor(5, 5);
  double east = 1e9, north = 0;
  for (const auto& p : poly) {
    const Eigen::Vector2d d = p - sensor;
    const double a = std::atan2(d.y(), d.x());
    if (std::abs(a) < 0.6 * std::numbers::pi / 180) east = std::min(east, d.norm());
    if (std::abs(a - std::numbers::pi / 2) < 0.6 * std::numbers::pi / 180) north = std::max(north, d.norm());
  }
  EXPECT_NEAR(east, 10.0, 1e-3);
  EXPECT_NEAR(north, 50.0, 1e-9);
  EXPECT_TRUE(visible_area(PointCloud{}, 50.0).empty());
}

}  // namespace
}  // namespace autocast::perception
