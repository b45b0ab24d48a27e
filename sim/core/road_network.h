// The static road network as plain values: lane centre lines with widths and direction of travel,
// junction outlines, and building footprints. Read from SUMO by the bridge (sim), used by the
// LiDAR scene and drivable space (perception), the planner's grid and the radio's NLOS test.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace autocast {

// A connection from a lane to a lane of the next edge, through an internal junction lane.
struct LaneLink {
  std::string to_lane;
  std::string via_lane;  // first internal lane ("" without internal links)
  bool operator==(const LaneLink&) const = default;
};

struct Lane {
  std::string id;                       // SUMO lane id, e.g. "E0_0"
  std::string edge;                     // SUMO edge id
  int index = 0;                        // 0 = rightmost lane of its edge
  std::vector<Eigen::Vector3d> shape;   // centre line in driving direction (x, y, z in metres)
  double width_m = 3.2;
  double speed_limit_mps = 13.89;
  bool internal = false;                // inside a junction (SUMO ":..." lanes)
  bool allows_cars = true;
  std::vector<LaneLink> links;          // successors (internal lanes link on to their single successor)
  bool operator==(const Lane&) const = default;
};

struct Junction {
  std::string id;
  Eigen::Vector2d center{0, 0};
  std::vector<Eigen::Vector2d> outline;  // polygon, map frame
  bool traffic_light = false;            // controlled by a traffic-light programme (an RSU site)
  bool operator==(const Junction&) const = default;
};

struct Building {
  std::string id;
  std::vector<Eigen::Vector2d> footprint;  // closed polygon (first != last), map frame
  double height_m = 10.0;
  bool operator==(const Building&) const = default;
};

struct RoadNetwork {
  std::vector<Lane> lanes;
  std::vector<Junction> junctions;
  std::vector<Building> buildings;
  Eigen::Vector2d min_xy{0, 0};  // bounding box of everything above
  Eigen::Vector2d max_xy{0, 0};

  const Lane* find_lane(const std::string& id) const {
    for (const auto& l : lanes)
      if (l.id == id) return &l;
    return nullptr;
  }
};

}  // namespace autocast
