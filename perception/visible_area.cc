#include "perception/visible_area.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace autocast::perception {

std::vector<Eigen::Vector2d> visible_area(const PointCloud& cloud, double range_m, int sectors) {
  if (cloud.points_world.empty() || sectors < 3 || !(range_m > 0)) return {};
  const Eigen::Vector2d sensor = cloud.sensor_pose.translation().head<2>();
  const double sector_rad = 2 * std::numbers::pi / sectors;
  std::vector<double> reach(static_cast<std::size_t>(sectors), range_m);
  for (std::size_t i = 0; i < cloud.points_world.size(); ++i) {
    if (i < cloud.tags.size() && cloud.tags[i].kind == HitKind::kGround) continue;  // the road does not block
    const Eigen::Vector2d d = cloud.points_world[i].head<2>().cast<double>() - sensor;
    const double r = d.norm();
    if (r < 1e-6) continue;
    const double a = std::atan2(d.y(), d.x()) + std::numbers::pi;  // [0, 2 pi]
    const int k = std::min(sectors - 1, static_cast<int>(a / sector_rad));
    reach[static_cast<std::size_t>(k)] = std::min(reach[static_cast<std::size_t>(k)], r);
  }
  std::vector<Eigen::Vector2d> polygon;
  polygon.reserve(reach.size());
  for (int k = 0; k < sectors; ++k) {
    const double a = (k + 0.5) * sector_rad - std::numbers::pi;
    polygon.push_back(sensor + reach[static_cast<std::size_t>(k)] * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return polygon;
}

}  // namespace autocast::perception
