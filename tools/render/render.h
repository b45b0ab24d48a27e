// Bird's-eye PNG of one vehicle's perception for humans: lanes and buildings, the LiDAR points
// (coloured by height above the road or by what they hit), the extracted objects' boxes with ids, the
// shadows those objects cast from the sensor (the occluded area), and ground-truth vehicle outlines.
#pragma once

#include <string>
#include <vector>

#include "perception/types.h"
#include "sim/core/road_network.h"
#include "sim/core/status.h"
#include "sim/core/world.h"

namespace autocast::perception {

enum class ColorBy { kHeight, kHitKind };

struct RenderOptions {
  double metres_per_pixel = 0.1;
  double half_extent_m = 60.0;  // image covers +-this around the sensor
  ColorBy color = ColorBy::kHeight;
  bool shadows = true;
  bool truth_outlines = true;   // ground-truth vehicle boxes, thin grey
  double shadow_range_m = 120.0;
  bool operator==(const RenderOptions&) const = default;
};

struct RenderInput {
  const RoadNetwork* net = nullptr;
  const WorldSnapshot* world = nullptr;            // for truth outlines
  const PointCloud* cloud = nullptr;
  std::vector<OrientedBox2> boxes;                 // extracted objects (map frame)
  std::vector<int> ids;                            // label per box
  std::string title;
};

// Writes the image; Error names the file when OpenCV cannot write it or the options are invalid.
Status render_bev_png(const std::string& path, const RenderInput& in, const RenderOptions& options = {});

}  // namespace autocast::perception
