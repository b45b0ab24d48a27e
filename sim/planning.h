// Fusion and planning: what a planning vehicle's planner is handed each decision interval. The ego
// fuses received objects with its own tracks (outside mode single); every other planner uses its
// own sensor only (the collider "only uses its own sensors", chapter 4).
#pragma once

#include <vector>

#include "perception/fusion.h"
#include "perception/plausibility.h"
#include "sim/fleet.h"

namespace autocast::sim {

struct PlannerInput {
  std::vector<perception::Track> tracks;  // own first, then received (Track::shared)
  long long shared = 0;                   // received tracks handed on
  double staleness_ms_sum = 0.0;          // their ages, summed
  // With the plausibility check: its verdict on each received object (rejected ones are not fused).
  struct Checked {
    VehicleId sender;
    TrackId source;  // the sender's track id
    perception::Verdict verdict = perception::Verdict::kAccepted;
  };
  std::vector<Checked> checked;
};

// Own tracks plus the objects in `self`'s inbox (those older than `lifetime` are dropped from it).
// A received track's ground-truth vehicle (for the outcome bookkeeping only) is that of the
// sender's current track it came from. With `defense`, received objects the plausibility check
// (perception/plausibility.h) rejects are left out.
PlannerInput fused_input(FleetVehicle& self, const Fleet& fleet, Time now, Time lifetime,
                         const perception::FusionConfig& fusion, const perception::PlausibilityConfig* defense = nullptr);
PlannerInput own_input(const FleetVehicle& self);

// Whether the input holds the collider from the own sensor / from a shared object.
struct ColliderSeen {
  bool own = false;
  bool shared = false;
};
ColliderSeen collider_seen(const PlannerInput& input, VehicleId collider);

}  // namespace autocast::sim
