// Ground-truth visibility for validating the spatial reasoning (spatial.h): does vehicle j's sensor
// see object k, judged by Embree rays from j's sensor to points on k's true body in the full 3-D scene
// (ground, buildings and every vehicle; j's own body excepted). Metrics and tests only, never the
// algorithm.
//
// Definition. The samples are points on the faces of k's prototype mesh (scene.h prototype_boxes, scaled
// to k's vType and placed at its pose) that face j's sensor, spacing_m apart on each face (at least 2 x 2
// per face), and within j's range. A sample is reached when the ray from j's sensor to it meets nothing
// but k itself before it (end_slack_m short of it); a hit on j's own body is looked past (the rule
// ignores self-occlusion as well). k is visible to j when at least min_fraction of its samples are
// reached: 10% by default, about what j's LiDAR needs for k to become an object (a car's face at 50 m
// gives an HDL-64E some 100 returns, 10% of them is several times extraction's min_points).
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
  double spacing_m = 0.5;       // sample spacing on each face
  double min_fraction = 0.1;    // visible when at least this fraction of the samples is reached
  double end_slack_m = 0.15;    // a ray counts as arriving when it gets this close to its sample
  bool operator==(const TruthVisibilityConfig&) const = default;
};

struct TruthView {
  int samples = 0;   // samples on faces turned to the sensor, within range
  int reached = 0;   // of them, reached unobstructed
  double fraction() const { return samples ? static_cast<double>(reached) / samples : 0.0; }
  bool visible(const TruthVisibilityConfig& c = {}) const { return samples > 0 && fraction() >= c.min_fraction; }
};

// How much of `target` the sensor of `viewer` at `sensor` sees (the definition above).
TruthView truth_view(const Scene& scene, const Eigen::Vector3d& sensor, VehicleId viewer, const VehicleState& target,
                     double range_m, const TruthVisibilityConfig& config = {});

struct VisibilityAgreement {
  int pairs = 0;            // (object k of i, receiver j) pairs judged
  int agree = 0;
  int rule_visible = 0;     // v(i,k),j true by the shadow rule
  int truth_visible = 0;    // true by the Embree rays (truth_view)
  int false_visible = 0;    // rule visible, truth hidden
  int false_hidden = 0;     // rule hidden, truth visible
  double ratio() const { return pairs ? static_cast<double>(agree) / pairs : 1.0; }
  void add(bool rule, bool truth);
  VisibilityAgreement& operator+=(const VisibilityAgreement& o);
};

// Every vehicle i scans (lidar config, seeded by run_seed), extracts objects and judges v(i,k),j for
// every other vehicle j within i's range plus j's range; compared with truth_view().visible(). Objects without a
// ground-truth vehicle and objects that are j itself are skipped. map_occluders: the network's buildings
// also cast shadows (spatial.h extension). The scene must hold `world`.
VisibilityAgreement measure_visibility_agreement(const Scene& scene, const RoadNetwork& net, const WorldSnapshot& world,
                                                 const LidarConfig& lidar, const ExtractionConfig& extraction,
                                                 const VisibilityConfig& visibility, std::uint64_t run_seed,
                                                 bool map_occluders, int threads = 2);

}  // namespace autocast::perception
