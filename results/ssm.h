// Surrogate safety measures of one run, per ego-collider pair, as traffic engineering defines them
// (FHWA's Surrogate Safety Assessment Model, report FHWA-HRT-08-051; SUMO's device.ssm):
//   TTC   time to collision: how long until the two oriented boxes touch if both keep their current
//         velocity (2-D, headings fixed); the minimum over the run. +inf when never on a collision course
//         within kTtcHorizonS.
//   DRAC  deceleration rate to avoid the crash: closing speed / (2 TTC) (Cooper & Ferguson 1976, as
//         SSAM uses it); the maximum over the run.
//   PET   post-encroachment time over the conflict area, the cells of the plane both boxes swept
//         during the run (a 0.25 m raster): per cell, the time between the first vehicle leaving it
//         and the second entering it; the minimum over the cells. +inf without a conflict area.
//   the closest distance while both boxes cover the conflict area, or while one does and their
//         headings cross (30 degrees or more from parallel and from opposite): an ego stopped with its
//         nose at the edge of a crossing car's path while that car passes is as close as one inside it
//         (the raw closest distance is Metrics' own). Not "either" at any heading: a car passing in its
//         own lane beside an ego that waits in its own lane, where the ego later pulls out, is in the
//         conflict area while the ego is not, at opposite headings; that is no near miss.
// Pure geometry over what the run loop observed; nothing here touches SUMO.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <unordered_map>
#include <vector>

#include "sim/core/geometry.h"
#include "sim/core/world.h"

namespace autocast::results {

inline constexpr double kTtcHorizonS = 10.0;   // TTC beyond this is no conflict (SSAM's course test)
inline constexpr double kConflictCellM = 0.25; // raster of the swept paths

// A box and the velocity it keeps.
struct MovingBox {
  OrientedBox2 box;
  Eigen::Vector2d velocity{0, 0};  // m/s in the map frame
};
// A vehicle's box moving along its heading at its speed.
MovingBox moving_box(const VehicleState& v);

// Time until the boxes first touch at constant velocities: 0 when they touch now, +inf when not
// within horizon_s.
double time_to_collision(const MovingBox& a, const MovingBox& b, double horizon_s = kTtcHorizonS);

// The measures of one pair, or the worst over several (merge).
struct SsmSummary {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  double min_ttc_s = kInf;
  double max_drac_mps2 = 0.0;
  double pet_s = kInf;
  double closest_in_conflict_m = kInf;
  bool conflict_area = false;  // the swept paths overlapped
  void merge(const SsmSummary& o);
  bool operator==(const SsmSummary&) const = default;
};

// Feed one sample per traffic step; summary() evaluates what was seen so far.
class SsmTracker {
 public:
  // min_crossing_deg > 0: a cell counts for PET and the in-conflict distance only when the two
  // vehicles entered it at headings at least this far apart (SSAM classes conflicts under 30 degrees
  // as rear-end, which it judges by TTC: a follower in a queue is no crossing). 0: every shared cell.
  explicit SsmTracker(double min_crossing_deg = 0.0) : min_crossing_rad_(min_crossing_deg * kPi / 180.0) {}
  // Marks where the ego is at t_s, for steps where no other vehicle is observed with it.
  void observe_ego(double t_s, const MovingBox& ego);
  // `other` names the pair (a vehicle id); its samples must come in increasing time.
  void observe(double t_s, const MovingBox& ego, int other, const MovingBox& other_box);
  SsmSummary summary() const;                  // worst over the pairs
  SsmSummary pair_summary(int other) const;    // one pair

 private:
  struct Occupancy {
    double first_s = 0.0;
    double last_s = 0.0;
    double heading_rad = 0.0;  // of the box that entered first
  };
  using Raster = std::unordered_map<std::uint64_t, Occupancy>;
  struct Sample {
    double t_s;
    OrientedBox2 ego;
    OrientedBox2 other;
  };
  struct Pair {
    double min_ttc_s = SsmSummary::kInf;
    double max_drac_mps2 = 0.0;
    Raster other_cells;
    std::vector<Sample> samples;
  };
  static void mark(Raster& raster, const OrientedBox2& box, double t_s);
  Raster ego_cells_;
  double ego_last_t_ = -SsmSummary::kInf;
  std::map<int, Pair> pairs_;
  double min_crossing_rad_ = 0.0;
};

}  // namespace autocast::results
