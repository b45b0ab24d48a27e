// The sensing stage of one equipped vehicle: a LiDAR frame against the committed scene -> objects ->
// tracks, with velocities kept only where they are steady.
#pragma once

#include <vector>

#include "perception/objects.h"
#include "perception/scene.h"
#include "perception/tracking.h"
#include "sim/fleet.h"

namespace autocast::sim {

// What counts as moving: a track seen in at least min_hits frames whose velocity is known to better
// than sigma_ratio of its magnitude and whose centre has covered at least covered_ratio of the
// distance that velocity implies since it was first seen. A parked truck that LiDAR splits into
// fragments yields tracks whose centre jumps between fragments: a few to 20 m/s of phantom velocity
// that flips sign, which would stop planners for nothing and make the truck "relevant". Applied to
// every vehicle's tracks, so senders share (and judge relevance with) filtered velocities.
struct SteadyVelocity {
  int min_hits = 4;
  double sigma_ratio = 0.5;
  double covered_ratio = 0.5;
};
void keep_steady_velocities(std::vector<perception::Track>& tracks, FirstSeen& first_seen, Time now,
                            const SteadyVelocity& config);

struct SensingContext {
  const perception::Scene& scene;  // committed at the world `self` comes from
  const perception::ObjectExtractor& extractor;
  const perception::Tracker& tracker;
  SteadyVelocity steady;
};

// One frame of `v`'s LiDAR from `self` (its state in the scene's world), captured at `t`.
void sense(FleetVehicle& v, const VehicleState& self, Time t, const SensingContext& ctx);

}  // namespace autocast::sim
