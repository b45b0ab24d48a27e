// Ground-truth visibility for validating the spatial reasoning (spatial.h): does vehicle j's sensor
// see object k, judged by Embree rays from j's sensor to k's LiDAR points in the full 3-D scene
// (buildings and every vehicle, j's own body excepted). Metrics and tests only, never the algorithm.
#pragma once

#include <span>

#include <Eigen/Core>

#include "perception/lidar.h"
#include "perception/objects.h"
#include "perception/scene.h"
#include "perception/spatial.h"
#include "sim/core/road_network.h"
#include "sim/core/world.h"

namespace autocast::perception {

struct TruthVisibilityConfig {
  int max_points = 48;          // rays per object (evenly subsampled points)
  double end_slack_m = 0.15;    // a ray counts as arriving when it gets this close to the point
  bool operator==(const TruthVisibilityConfig&) const = default;
};

// True when at least one of k's points within range_m of `sensor` is reached unobstructed (a ray
// that first hits k's own vehicle `target` also counts: j sees k, only another face of it).
bool truth_visible(const Scene& scene, const Eigen::Vector3d& sensor, VehicleId viewer, VehicleId target,
                   std::span<const Eigen::Vector3f> points_world, double range_m,
                   const TruthVisibilityConfig& config = {});

struct VisibilityAgreement {
  int pairs = 0;            // (object k of i, receiver j) pairs judged
  int agree = 0;
  int rule_visible = 0;     // v(i,k),j true by the shadow rule
  int truth_visible = 0;    // true by the Embree rays
  int false_visible = 0;    // rule visible, truth hidden
  int false_hidden = 0;     // rule hidden, truth visible
  double ratio() const { return pairs ? static_cast<double>(agree) / pairs : 1.0; }
};

// Every vehicle i scans (lidar config, seeded by run_seed), extracts objects and judges v(i,k),j for
// every other vehicle j within i's range plus j's range; compared with truth_visible. Objects without a
// ground-truth vehicle and objects that are j itself are skipped. map_occluders: the network's buildings
// also cast shadows (spatial.h extension). The scene must hold `world`.
VisibilityAgreement measure_visibility_agreement(const Scene& scene, const RoadNetwork& net, const WorldSnapshot& world,
                                                 const LidarConfig& lidar, const ExtractionConfig& extraction,
                                                 const VisibilityConfig& visibility, std::uint64_t run_seed,
                                                 bool map_occluders, int threads = 2);

}  // namespace autocast::perception
