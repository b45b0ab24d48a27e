// Synthetic scheduling instances in the chapter's setting (§4.4.4: vehicles entering and leaving a
// 4-way intersection from all directions, an RSU scheduling every vehicle within the domain radius
// R/2). Used by `autocast bench-scheduler`, the Google Benchmark and the tests until recorded
// simulator ticks exist.
//
// The model, step by step (every number is an IntersectionConfig field, settable with --set):
//  1. Roads: two crossing roads (x and y axes), `lanes_per_direction` lanes each way, right-hand
//     traffic; four corner buildings set back from the road edge (the urban occluders).
//  2. Vehicles: slots every `slot_spacing_m` along every inbound and outbound lane from
//     `stop_line_m` to `domain_radius_m` (extended when more vehicles are asked for than 70% of
//     the slots); C slots are drawn without replacement, jittered +-1 m. `truck_fraction` of them
//     are trucks. `stopped_fraction` of the inbound vehicles wait (speed 0); the others drive at
//     5-13 m/s. Inbound vehicles go straight (60%), left (20%) or right (20%).
//  3. Pedestrians: round(`pedestrians_per_vehicle` x C) on the four crosswalks, walking across.
//  4. Visibility: LiDAR at the box centre; entity k is seen by j when within `lidar_range_m` and at
//     least one of 5 rays (centre and 4 inset corners) misses every other vehicle box and building.
//     The seen fraction of rays scales the points.
//  5. Objects of sender i: every entity it sees; points = points_ref * (ref_distance / d)^2 * class
//     factor (car 1, truck 2.5, pedestrian 0.3) * seen fraction, clamped to [min_points,
//     max_points]; size = points * bytes_per_point (24 B, AutoCast). The chapter fixes only the
//     maximum (200 points, §4.1); the fall-off with distance and the 10-point minimum are ours.
//  6. Relevance r(k, j) = 1 when k's and j's predicted paths over `horizon_s` (constant speed along
//     their lane and manoeuvre) come within `conflict_distance_m` at times at most
//     `conflict_window_s` apart; visibility v(k, j) = 1 when j sees k itself. y = (1 - v) r (§4.2.1).
//  7. Channel: p_ij = 1 / (1 + exp((d_ij - p_d50_m) / p_scale_m)), a logistic fall-off with distance.
//  8. Frames: `frames` equal frames of `interval_ms` at `bandwidth_mbps` (7.2 Mbps, 100 ms).
// Seeded and deterministic: RngStream(seed, "scheduler.generator", instance).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "scheduler/problem.h"
#include "sim/core/geometry.h"
#include "sim/core/world.h"

namespace autocast::scheduler {

struct IntersectionConfig {
  double domain_radius_m = 50.0;        // R/2: RSU scheduling domain (cluster of 100 m, autocast-facts.md)
  int lanes_per_direction = 2;          // per road and direction
  double lane_width_m = 3.5;            // typical urban lane
  double slot_spacing_m = 9.0;          // vehicle slots along a lane (a queue at ~2 m gaps incl. trucks)
  double stop_line_m = 12.0;            // centre to the first slot: junction box plus crosswalk
  double truck_fraction = 0.15;         // trucks are the occluders of the NHTSA scenarios
  double stopped_fraction = 0.3;        // inbound vehicles waiting (speed 0) at the stop line or in a queue
  double pedestrians_per_vehicle = 0.2; // pedestrians on crosswalks per vehicle
  double building_setback_m = 2.0;      // corner buildings this far from the road edge (a sidewalk); < 0: none
  double lidar_range_m = 100.0;         // HDL-64E class range
  double points_ref = 200.0;            // points on a car at ref distance: AutoCast's ~200-point clouds
  double points_ref_distance_m = 10.0;  // distance at which a car yields points_ref points
  int min_points = 10;                  // a detection needs a few points (the chapter gives no minimum)
  int max_points = 200;                 // the chapter's maximum (§4.1: "up to 200 points, requiring 38.4 kbits"; 4.8 kB)
  int bytes_per_point = 24;             // three float64 per point (autocast-facts.md)
  double horizon_s = 5.0;               // prediction horizon for relevance (their planner: 5 s)
  double conflict_distance_m = 2.5;     // paths closer than this conflict
  double conflict_window_s = 5.0;       // ... when the pass times differ by at most this (= horizon: paths cross)
  double p_d50_m = 150.0;               // distance of 50% delivery probability
  double p_scale_m = 15.0;              // logistic width
  double bandwidth_mbps = 7.2;          // LTE-V2X QPSK 10 MHz
  double interval_ms = 100.0;           // decision interval T_d
  int frames = 4;                       // N frames per interval (25 ms each by default)
  bool operator==(const IntersectionConfig&) const = default;
};

// Sets one field by its name (the names above without units changed); the error names the key
// and lists the valid ones, or names the value and what was expected.
// A finite number from `--set key=value`; the error names the key and value.
Expected<double> parse_set_number(std::string_view key, std::string_view value);
Status set_generator_param(IntersectionConfig& config, std::string_view key, std::string_view value);
std::vector<std::string> generator_param_keys();
Status validate(const IntersectionConfig& config);

struct GeneratedInstance {
  SchedulingProblem problem;
  int pedestrians = 0;
  int trucks = 0;
  double mean_objects_per_vehicle = 0.0;
  int relevant_objects = 0;  // objects with at least one interested receiver
};

Expected<GeneratedInstance> generate_intersection(const IntersectionConfig& config, int vehicles, std::uint64_t seed,
                                                  std::uint64_t instance = 0);

// Steps 4-8 of the same model on a recorded simulator tick: every car, truck or bus within
// domain_radius_m of `rsu` is a vehicle of the scheduling domain (problem.vehicles carries the
// snapshot's ids); pedestrians, bicycles and vehicles outside the domain are objects only. The
// snapshot has no routes, so paths are predicted at constant velocity along the heading.
// `buildings` are the occluders of the map (e.g. from the scenario's polygons). Errors when no
// vehicle is in the domain or the config is invalid.
Expected<GeneratedInstance> problem_from_snapshot(const WorldSnapshot& snapshot, const std::vector<OrientedBox2>& buildings,
                                                  const IntersectionConfig& config,
                                                  const Eigen::Vector2d& rsu = Eigen::Vector2d::Zero());

}  // namespace autocast::scheduler
