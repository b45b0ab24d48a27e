// Fusion of received object clouds (AutoCast §4.3.2, "Perspective transformation"): a sender transmits an
// object's points in its own sensor frame V_s with its pose T_s (sender -> map); the receiver with pose
// T_r re-positions them as V_r = T_r^-1 * T_s * V_s, marks them in its occupancy grid and adds them to
// its object list as shared tracks carrying sender and age.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "perception/objects.h"
#include "perception/types.h"

namespace autocast::perception {

struct SharedObject {
  VehicleId sender;
  TrackId source_id;                           // the sender's track id
  Time capture_time;                           // time of the sender's LiDAR frame
  Eigen::Isometry3d sender_pose = Eigen::Isometry3d::Identity();  // T_s: sender sensor frame -> map
  std::vector<Eigen::Vector3f> points_sender;  // V_s
  Eigen::Vector2d velocity_mps{0, 0};          // sender's estimate, map frame
  std::int64_t payload_bytes = 0;
};

// V_r = T_r^-1 * T_s * V_s for every point.
std::vector<Eigen::Vector3f> transform_points(std::span<const Eigen::Vector3f> points_sender,
                                              const Eigen::Isometry3d& sender_pose, const Eigen::Isometry3d& receiver_pose);

// Packages a sender's track for transmission (points into the sender's sensor frame).
SharedObject make_shared(const Track& track, VehicleId sender, const Eigen::Isometry3d& sender_pose, Time capture_time,
                         int bytes_per_point = kBytesPerPoint);

struct FusionConfig {
  // A received object this close to an own track, or whose box overlaps an own track's, is that object
  // (two vehicles cannot overlap; the centre gate alone misses a long truck seen from two ends).
  double duplicate_gate_m = 1.5;
  bool operator==(const FusionConfig&) const = default;
};

struct FusedView {
  std::vector<Track> tracks;                               // own tracks first, then received ones
  std::vector<std::vector<Eigen::Vector3f>> points_receiver;  // per track, in the receiver's sensor frame
  std::vector<int> source;                                 // per track: index into `received`, -1 for own
};

// Merges received objects into the receiver's own tracks (and its grid when given). Received objects
// that duplicate an own track or an earlier received one are dropped; the others become tracks with
// shared = true, sender, age = now - capture_time, box fitted to the transformed points, and ids
// 1'000'000 * (sender + 1) + source id (distinct from own ids, stable across frames).
FusedView fuse(const std::vector<Track>& own, std::span<const SharedObject> received,
               const Eigen::Isometry3d& receiver_pose, Time now, OccupancyGrid* grid = nullptr,
               const FusionConfig& config = {});

}  // namespace autocast::perception
