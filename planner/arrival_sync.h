// Arrival synchronisation of a scripted actor to a reference vehicle (the reference's red-light
// runner, AutoCastSim's SyncArrival): every decision interval, until the actor is within hold_m of
// its conflict point, its speed is steered toward reaching the point delta_s after the reference's
// current predicted arrival (remaining distance / current speed, closed-loop on the reference's actual
// state), by a gain on the difference of the two times-to-point and inside its acceleration and
// braking limits. From hold_m on it drives at its base speed and never brakes. Pure and
// deterministic: the caller keeps the state value.
#pragma once

namespace autocast::planner {

struct ArrivalSyncParams {
  double gain_mps2_per_s = 2.0;    // acceleration per second of timing error (late: speed up; early: brake)
  double hold_m = 25.0;            // within this distance of its point: base speed, no more braking
  // The reference's time-to-point uses max(its speed, this): a standing reference (infinite time)
  // slows the actor down, yet the actor still closes in on the point and reaches hold_m in finite time
  // (the run: sync.ego_floor_ratio x the ego's route speed).
  double reference_floor_mps = 1.0;
  double accel_mps2 = 2.0;         // the actor's limits for the synchronised speed
  double brake_mps2 = 6.0;
  double max_speed_ratio = 1.5;    // the synchronised speed stays at most this times the base speed
  bool operator==(const ArrivalSyncParams&) const = default;
};

struct ArrivalSyncState {
  bool holding = false;  // reached hold_m (or passed the point): base speed from then on
  bool operator==(const ArrivalSyncState&) const = default;
};

struct ArrivalSyncInput {
  double own_distance_m = 0.0;        // along its path to its conflict point (negative: past it)
  double own_speed_mps = 0.0;
  double reference_distance_m = 0.0;  // the reference's remaining distance to its conflict point
  double reference_speed_mps = 0.0;
  double delta_s = 0.0;               // arrive this long after the reference would
  double base_speed_mps = 0.0;
  double dt_s = 0.1;                  // until the next update
};

// The target speed for the next dt_s; updates `state` (holding once within hold_m).
double synced_speed(const ArrivalSyncParams& p, ArrivalSyncState& state, const ArrivalSyncInput& in);

}  // namespace autocast::planner
