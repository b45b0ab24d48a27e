#include "planner/arrival_sync.h"

#include <algorithm>
#include <limits>

namespace autocast::planner {

double synced_speed(const ArrivalSyncParams& p, ArrivalSyncState& state, const ArrivalSyncInput& in) {
  // The reference already past its point: nothing left to meet.
  if (in.own_distance_m <= p.hold_m || in.reference_distance_m <= 0.0) state.holding = true;
  if (state.holding) return in.base_speed_mps;
  const double target_s = in.reference_distance_m / std::max(in.reference_speed_mps, p.reference_floor_mps) + in.delta_s;
  const double own_s = in.own_speed_mps > 1e-6 ? in.own_distance_m / in.own_speed_mps : std::numeric_limits<double>::infinity();
  // own_s > target_s: it would be late, so it speeds up; earlier than the target: it brakes.
  const double accel = std::clamp(p.gain_mps2_per_s * (own_s - target_s), -p.brake_mps2, p.accel_mps2);
  return std::clamp(in.own_speed_mps + accel * in.dt_s, 0.0, p.max_speed_ratio * in.base_speed_mps);
}

}  // namespace autocast::planner
