// Spatial reasoning of AutoCast §4.3.1: vehicle i decides, for every object k in its view and every
// other vehicle j, whether j can see k (visibility v(i,k),j) and whether k matters to j (relevance
// r(i,k),j). Only boxes i knows are used: its own tracks and its own body.
//
// Visibility, as the chapter defines it: "vehicle i traces a ray from vehicle j's current position
// around every object o(i,k') in its own view (o(i,k') includes vehicle i itself). If o(i,k) falls into
// the shadow of o(i,k'), v(i,k),j is false. If no such o(i,k') exists, and if o(i,k) is within the LiDAR
// range of j, v(i,k),j is true."
//   Implementation: the shadow of box B from point p is S = B + cone(B - p), the region whose segment to
//   p crosses B: exactly the angular interval B subtends at p, beyond B's near boundary. S is convex, so
//   k "falls into" S iff all four corners of k's box do (corner c is in S iff segment p-c meets B). One
//   occluder must cover k on its own (the chapter's "such o(i,k')"); k partly shadowed stays visible.
//   Occluders whose box contains p (j itself, as i sees it) and k itself are skipped. "Within the LiDAR
//   range": the nearest point of k's box is within range_m of p.
//   Extension, used only when the caller passes them: map occluders (building footprints of the 3-D map
//   AutoCast assumes) cast shadows too, with the same corner test against the polygon.
//   Extension, off by default: with use_heights, B only occludes k if the sight line from j's sensor
//   height to k's top at k's nearest distance passes below B's top at B's farthest distance.
//
// Relevance: "r(i,k),j assesses whether vehicle j's trajectory can collide with o(i,k) ... by
// extrapolating these trajectories" (j's from its control message, k's from heading and velocity
// estimated over frames). Implementation: sample t from now to now + horizon every step_s; j's box
// (its length and width, inflated by margin_m) at j's trajectory pose at t (clamped at its last
// waypoint), k's box moved by its track velocity * (t - now); the first t where the boxes intersect is
// the time to collision. Boolean variant: a collision within the horizon. Reciprocal variant:
// 1 / TTC in milliseconds, "a value between 0 and 1", clamped to 1 for TTC < 1 ms; 0 without collision.
// With time_slack_s > 0, k's box at t is the bounding box (aligned with k's velocity) of its positions
// over the slack window, a conservative superset of the swept region.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "perception/types.h"
#include "sim/core/geometry.h"
#include "sim/core/trajectory.h"

namespace autocast::perception {

// A box vehicle i knows, with its top height above the map datum (used only with use_heights).
struct KnownBox {
  OrientedBox2 box;
  double z_top_m = 1.5;
  bool operator==(const KnownBox&) const = default;
};

// A static occluder from the map: a building footprint (closed polygon) and its roof height.
struct MapOccluder {
  std::vector<Eigen::Vector2d> footprint;
  double z_top_m = 10.0;
  bool operator==(const MapOccluder&) const = default;
};

// i's box for one of its objects, completed where i saw only one face: a box thinner than min_width_m
// is widened to it on the side away from i's sensor (where the unseen part of a vehicle must be), so
// the object casts the shadow of a vehicle rather than of a sheet. z_top from the object's points.
KnownBox known_box(const DetectedObject& object, const Eigen::Vector2d& observer_xy, double min_width_m = 1.5);

struct ViewerSensor {
  Eigen::Vector2d position{0, 0};  // j's sensor (map frame)
  double z_m = 1.8;                // j's sensor height (only with use_heights)
  double range_m = 100.0;          // j's LiDAR range
  bool operator==(const ViewerSensor&) const = default;
};

struct VisibilityConfig {
  bool use_heights = false;        // the height extension above; false = the chapter's 2-D rule
  bool operator==(const VisibilityConfig&) const = default;
};

// True when some point of `b` lies on the segment from p to q (p outside b).
bool segment_hits_box(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const OrientedBox2& b);
// True when `target` lies entirely in the shadow `occluder` casts from p.
bool in_shadow(const OrientedBox2& target, const OrientedBox2& occluder, const Eigen::Vector2d& p);

// v(i,k),j for target index k within `known` (i's tracks and i's own box); the others are occluders.
bool visible(std::span<const KnownBox> known, std::size_t k, const ViewerSensor& j, const VisibilityConfig& config = {},
             std::span<const MapOccluder> map_occluders = {});
// v(i,k),j for every k in `known`.
std::vector<bool> visibility(std::span<const KnownBox> known, const ViewerSensor& j, const VisibilityConfig& config = {},
                             std::span<const MapOccluder> map_occluders = {});
// True when `target` lies entirely in the shadow the polygon casts from p (every corner's segment to p
// crosses or ends in the polygon); false when p is inside the polygon.
bool in_shadow(const OrientedBox2& target, const MapOccluder& occluder, const Eigen::Vector2d& p);

struct RelevanceConfig {
  double horizon_s = 5.0;   // how far ahead trajectories are extrapolated
  double step_s = 0.05;     // sampling step of the extrapolation
  double margin_m = 0.5;    // j's box is inflated by this on every side (safety envelope)
  // Timing uncertainty: k may be up to this much early or late on its constant-velocity path (and j
  // may slow down), so k's box at t covers its positions over [t - slack, t + slack] (never behind
  // where it is now). 0 is the plain simultaneous-intersection test.
  double time_slack_s = 0.0;
  bool operator==(const RelevanceConfig&) const = default;
};

struct Relevance {
  bool can_collide = false;      // boolean r(i,k),j
  double ttc_s = -1.0;           // time to collision, -1 when none within the horizon
  double inverse_ttc_ms = 0.0;   // reciprocal r(i,k),j: 1 / TTC[ms], in [0, 1]
  bool operator==(const Relevance&) const = default;
};

// r(i,k),j from j's trajectory and body size and k's track (centre, size, velocity) at time now.
Relevance relevance(const Trajectory& j_trajectory, double j_length_m, double j_width_m, const Track& k, Time now,
                    const RelevanceConfig& config = {});

}  // namespace autocast::perception
