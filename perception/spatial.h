// Spatial reasoning of AutoCast §4.3.1: vehicle i decides, for every object k in its view and every
// other vehicle j, whether j can see k (visibility v(i,k),j) and whether k matters to j (relevance
// r(i,k),j). Only boxes i knows are used: its own tracks and its own body.
//
// Visibility, as the chapter defines it: "vehicle i traces a ray from vehicle j's current position
// around every object o(i,k') in its own view (o(i,k') includes vehicle i itself). If o(i,k) falls into
// the shadow of o(i,k'), v(i,k),j is false. If no such o(i,k') exists, and if o(i,k) is within the LiDAR
// range of j, v(i,k),j is true."
//   Implementation (VisibilityConfig::chapter()): the shadow of box B from point p is S = B + cone(B - p),
//   the region whose segment to p crosses B: exactly the angular interval B subtends at p, beyond B's
//   near boundary. S is convex, so k "falls into" S iff all four corners of k's box do (corner c is in S
//   iff segment p-c meets B). One occluder must cover k on its own (the chapter's "such o(i,k')"); k
//   partly shadowed stays visible. Occluders that are j itself (their box contains p, or comes within
//   viewer_body_m of it) and k itself are skipped. "Within the LiDAR range": the nearest point of k's box
//   is within range_m of p.
// Extensions (VisibilityConfig::extended() is what the run loop uses; each can be switched on alone):
//   use_heights: a sight line goes from j's sensor (x, y, z) to the top of k (k's z_top) and B blocks it
//     only where the line, inside B's footprint, is below B's top (B is a vertical prism from the ground
//     to z_top: the line's lowest point over B is at one end of its crossing). The line to k's top is
//     the highest line at that (x, y), so if it is blocked every lower point of k is too. Roof sensors
//     see over cars; LiDAR rays from 2 m do.
//   combine_occluders: k is hidden when every sight line to it is blocked by SOME occluder (the union of
//     the shadows), not necessarily one: LiDAR extraction often splits a long truck into fragments, and
//     two fragments together hide what neither hides alone. Sight lines go to points along k's outline,
//     aim_spacing_m apart (corners included), which samples the angular interval k subtends at j.
//   map occluders: building footprints of the 3-D map AutoCast assumes cast shadows too (same tests
//     against the polygon; with use_heights the polygon is a prism up to its roof height).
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

#include <array>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "perception/types.h"
#include "sim/core/geometry.h"
#include "sim/core/trajectory.h"
#include "sim/core/world.h"

namespace autocast::perception {

// A box vehicle i knows, with its top height above the map datum (used only with use_heights).
struct KnownBox {
  OrientedBox2 box;
  double z_top_m = 1.5;
  // As a target only: the roof its size class implies (a car 1.5 m; a truck or bus 3.5 m, known by a
  // footprint beyond a car's or points spanning >= 2 m of height), since a low or partial view often
  // misses the roof: a car's LiDAR sees a truck 20 m away only up to ~2.6 m. Occluders keep the
  // measured top, so this never hides anything.
  double class_top_m = 0.0;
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
// The same for a track (z_top from the points of its latest association; 1.5 m when it has none).
KnownBox known_box(const Track& track, const Eigen::Vector2d& observer_xy, double min_width_m = 1.5);
// Everything vehicle i knows for visibility: known_box() of each of its tracks, in their order (index k
// of a track is index k here), then i's own body last (the chapter: "o(i,k') includes vehicle i").
std::vector<KnownBox> known_boxes(std::span<const Track> tracks, const VehicleState& self, const Eigen::Vector2d& self_sensor_xy);

struct ViewerSensor {
  Eigen::Vector2d position{0, 0};  // j's sensor (map frame)
  double z_m = 1.8;                // j's sensor height (only with use_heights)
  double range_m = 100.0;          // j's LiDAR range
  bool operator==(const ViewerSensor&) const = default;
};

struct VisibilityConfig {
  bool use_heights = false;        // the height extension above; false = the chapter's 2-D rule
  bool combine_occluders = false;  // union of shadows; false = one occluder must hide k alone
  double aim_spacing_m = 0.5;      // sight-line targets along k's outline (combine_occluders)
  double viewer_body_m = 0.0;      // boxes within this of j's position are j itself (0: containing it)
  double same_vehicle_gap_m = 0.0; // occluders closer than this to k are parts of k (fragments), not occluders
  // The chapter's rule as written: 2-D, one occluder at a time.
  static VisibilityConfig chapter() { return {}; }
  // The run loop's rule: heights (targets at least their size class's roof, KnownBox::class_top_m),
  // i's fragments of j (within 1 m of j's centre, which lies >= half a vehicle width inside j's body)
  // not taken as occluders of j's own view, and boxes within 1.5 m of k taken as fragments of k (queued
  // vehicles stand >= 2 m apart). On the scenario worlds (sim/test/visibility_agreement_test.cc) this
  // agrees with the ray truth on 96.3% of pairs (94.7% when only a truck's footprint made it tall, not
  // also the height its points span; 93.6% without the size-class roof and the fragment gap). Combined
  // occluders are off: they agree less (i's partial boxes of one truck then hide its other parts).
  static VisibilityConfig extended() { return {true, false, 0.5, 1.0, 1.5}; }
  bool operator==(const VisibilityConfig&) const = default;
};

// True when some point of `b` lies on the segment from p to q (p outside b).
bool segment_hits_box(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const OrientedBox2& b);

// v(i,k),j for target index k within `known` (i's tracks and i's own box); the others are occluders.
bool visible(std::span<const KnownBox> known, std::size_t k, const ViewerSensor& j, const VisibilityConfig& config = {},
             std::span<const MapOccluder> map_occluders = {});
// v(i,k),j for every k in `known`.
std::vector<bool> visibility(std::span<const KnownBox> known, const ViewerSensor& j, const VisibilityConfig& config = {},
                             std::span<const MapOccluder> map_occluders = {});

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

// relevance() of one j against many tracks, with relevance()'s result exactly: j's inflated boxes
// along its trajectory (pose, corners, axes per step) are made once, and a track whose whole swept
// region (a bounding box of its positions over the horizon and slack) misses the bounding box of all
// of j's boxes is rejected without stepping. The control plane asks it for every (track, receiver).
class RelevanceProbe {
 public:
  // What a track contributes, made once per track for all receivers.
  class Target {
   public:
    Target(const Track& k, const RelevanceConfig& config);

   private:
    friend class RelevanceProbe;
    OrientedBox2 box;
    Eigen::Vector2d velocity{0, 0}, u{0, 0}, n{0, 0}, f{1, 0};  // f: the swept box's heading axis
    double speed = 0, lo_u = 0, hi_u = 0, lo_n = 0, hi_n = 0;
    bool sweeps = false;                      // time_slack_s > 0 and moving: swept_box's velocity-aligned box
    double reach = 0;                         // circumradius bound of its (swept) box at every step
    Eigen::Vector2d lo{0, 0}, hi{0, 0};       // bound of every swept box over the horizon
  };
  // Keeps a pointer to j_trajectory, which must outlive the probe.
  RelevanceProbe(const Trajectory& j_trajectory, double j_length_m, double j_width_m, Time now, const RelevanceConfig& config);
  // Not const: j's boxes are made at the first track that passes the coarse bound (most receivers
  // of a vehicle's object map are far from all its tracks and never need them).
  Relevance relevance(const Target& k);
  // j's boxes made now, so that the const relevance() below may serve many threads at once.
  void prepare();
  Relevance relevance(const Target& k) const;  // after prepare()
  const Trajectory& trajectory() const { return *trajectory_; }

 private:
  struct Step {
    std::array<Eigen::Vector2d, 4> corners;
    Eigen::Vector2d f;       // heading axis (cos, sin)
    Eigen::Vector2d centre;  // j's position
  };
  void make_steps();
  const Trajectory* trajectory_;
  double length_m_, width_m_;
  double reach_ = 0;  // circumradius of j's box with the margin
  double max_step_m_ = 0;  // j's largest move between steps
  static constexpr std::size_t kChunkSteps = 16;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> chunk_bounds_;  // bound of j's boxes per 16 steps
  Time now_;
  RelevanceConfig config_;
  Eigen::Vector2d coarse_lo_{0, 0}, coarse_hi_{0, 0};  // the waypoints' bound, widened by the box's reach
  bool made_ = false;
  std::vector<Step> steps_;                   // empty after make_steps: an empty trajectory
  Eigen::Vector2d lo_{0, 0}, hi_{0, 0};       // bound of every step's box
};

}  // namespace autocast::perception
