// Perception's public value types: what a LiDAR returns, what extraction and tracking produce.
// No Embree or OpenCV here: planner, sim and the control plane include this header.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/core/geometry.h"
#include "sim/core/ids.h"
#include "sim/core/time.h"

namespace autocast::perception {

// What a LiDAR ray hit: ground truth for tests and metrics, never used by the algorithms themselves.
enum class HitKind : std::uint8_t { kGround, kBuilding, kVehicle };

struct HitTag {
  HitKind kind = HitKind::kGround;
  VehicleId vehicle;  // valid when kind == kVehicle
  bool operator==(const HitTag&) const = default;
};

struct PointCloud {
  Time time;
  VehicleId sensor_vehicle;
  Eigen::Isometry3d sensor_pose = Eigen::Isometry3d::Identity();  // sensor frame -> map frame (its inverse gives sensor-frame points)
  std::vector<Eigen::Vector3f> points_world;   // map frame
  std::vector<HitTag> tags;                    // one per point
  std::size_t rays_cast = 0;
};

inline constexpr int kBytesPerPoint = 24;  // three float64 coordinates, as AutoCast transmits them

// An object extracted from one frame (a connected component of above-ground cells).
struct DetectedObject {
  ObjectId id;                         // index within the frame
  OrientedBox2 box;                    // map frame
  double z_min_m = 0.0;
  double z_max_m = 0.0;
  std::vector<Eigen::Vector3f> points_world;
  std::int64_t payload_bytes = 0;      // points * bytes per point
  VehicleId truth_vehicle;             // majority hit tag (ground truth, for metrics only)
};

// A tracked object: stable id across frames, constant-velocity Kalman state.
struct Track {
  TrackId id;
  OrientedBox2 box;                    // latest box, centre = filtered position
  Eigen::Vector2d velocity_mps{0, 0};
  double heading_rad = 0.0;            // of velocity when moving, of the box otherwise
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Identity();  // state (x, y, vx, vy)
  Time last_update;
  int hits = 0;                        // frames associated so far
  std::vector<Eigen::Vector3f> points_world;  // points of the latest association
  std::int64_t payload_bytes = 0;
  VehicleId truth_vehicle;             // ground truth, metrics only

  // Received from another vehicle (fusion) rather than seen by own sensor.
  bool shared = false;
  VehicleId sender;
  Time age;                            // now - capture time, for shared objects
};

}  // namespace autocast::perception
