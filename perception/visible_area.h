// The area one LiDAR scan shows, as a polygon for pictures: around the sensor, each azimuth sector
// reaches out to the nearest return from something standing on the map (a vehicle or a building) or,
// when nothing in the sector blocks the rays, to the LiDAR range. Its complement within range is the
// occluded area (the shadows of Fig. 4.6-4.8). Uses the rays' hit tags, so it is for display only.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "perception/types.h"

namespace autocast::perception {

// Polygon vertices in the map frame, counter-clockwise, one per sector; empty for an empty scan.
std::vector<Eigen::Vector2d> visible_area(const PointCloud& cloud, double range_m, int sectors = 720);

}  // namespace autocast::perception
