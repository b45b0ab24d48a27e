// Plausibility of received objects (defense.plausibility, README "Attacks"): a receiver checks each
// object another vehicle shared against what it observes itself and what the other senders report,
// before the object reaches its planner. Only what the receiver really has is used: its own tracks,
// its own body and sensor, and the objects (points, sender pose) it received.
//
// The rule, for a received object o (its box fitted to the received points) from sender s:
//   own:        an own track within support_m of o's centre: the receiver sees o itself (fusion
//               merges or keeps both as it always did). Not counted as a decision.
//   free space: else, o is rejected when the receiver's own LiDAR covers o's spot and found it empty:
//               with the receiver's latest scan, at least free_rays of its rays pass through o's volume
//               (its box, from ground_clear_m above its lowest point to its top) and none returns inside
//               it (a return there makes o the receiver's own, as above). Without a scan, by the run's
//               visibility model instead: o within range and visible from the receiver's sensor
//               (perception::visible, VisibilityConfig::extended(), the receiver's own tracks and body as
//               occluders). The model alone rejected 94% of the honest objects in the overtaking study:
//               the receiver's partial box of the truck it follows casts too short a shadow.
//   witnesses:  else, another sender w (any vehicle the receiver holds objects from, at the sensor pose
//               of its latest one; not o itself, i.e. w's sensor not within o's box grown by support_m)
//               contradicts o when o is visible from w by the same model (occluders: the receiver's
//               own tracks and body and every other received object), w reports objects around o's
//               spot (a centre within around_m) but none at it: w observes and shares that area and
//               saw no car there, or saw it elsewhere (a shifted object). o is rejected when at least
//               `witnesses` senders contradict it and no sender other than s reports it.
//   "At o" / "reports it" / "tracks it": a centre within support_m of o's, or a box overlapping o's
//   (partial views of one truck have centres metres apart).
// A witness that reports nothing around o is no evidence: AutoCast senders share only what they think
// the receiver cannot see, and an honest sender often thinks it can (it does not know the receiver's
// occluders), so silence is normal. Hence a phantom that is hidden from the receiver and far from
// anything others share is not detected.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "perception/spatial.h"
#include "perception/types.h"

namespace autocast::perception {

enum class Verdict {
  kOwn,           // the receiver tracks it itself
  kAccepted,      // plausible
  kFreeSpace,     // rejected: inside space the receiver sees as free
  kContradicted,  // rejected: other senders who should see it report nothing there
};
inline bool rejected(Verdict v) { return v == Verdict::kFreeSpace || v == Verdict::kContradicted; }

struct PlausibilityConfig {
  double support_m = 3.0;   // an own track / another sender's object this close to o's centre is o
  int witnesses = 1;        // contradicting senders needed to reject
  double around_m = 10.0;   // a witness reporting an object this close to o's centre observes o's area
  double range_m = 100.0;   // LiDAR range of the receiver and of the witnesses
  int free_rays = 10;       // the receiver's rays through o's volume that make it free space
  double ground_clear_m = 0.3;  // o's volume starts this far above its lowest point (ground returns)
  bool operator==(const PlausibilityConfig&) const = default;
};

// A received object in the map frame: its box, points and velocity (Track::box, points_world,
// velocity_mps), its sender and capture time (Track::sender, last_update) and that sender's sensor
// position at capture.
struct ReceivedClaim {
  Track track;
  Eigen::Vector3d sender_sensor{0, 0, 0};
};

// One verdict per claim, in order. `self` is the receiver's body, `self_sensor` its LiDAR (map frame),
// `cloud` its latest scan (map-frame points; nullptr: the visibility model decides free space).
// Each claim is first moved to where it is at `now` (Track::velocity_mps over now - last_update, the
// sender's capture time), so a mover's older copy is not taken for a car in space it has left.
std::vector<Verdict> check_plausibility(std::span<const Track> own, const VehicleState& self,
                                        const Eigen::Vector3d& self_sensor, std::span<const ReceivedClaim> claims,
                                        Time now, const PlausibilityConfig& config, const PointCloud* cloud = nullptr);

}  // namespace autocast::perception
