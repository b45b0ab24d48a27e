// Misbehaving senders (attack.*, README "Attacks"): what an attacker shares in place of its real
// tracks. An attacker still takes part in the control plane: its object map advertises exactly what
// it will send (sim/control_plane.h object_map over the forged tracks), and for every forged track it
// claims that every receiver it heard needs it (hidden from it and relevant: y = 1), so the RSU
// schedules it whatever the ego plans.
//   phantom:  attack.phantoms fake cars (attack.phantom_*_m), static, on the ego's route: the first
//             attack.phantom_ahead_m along the trajectory the ego broadcast, measured from where the ego
//             was when the attacker first heard a route from it (a trajectory that goes somewhere), the
//             others attack.phantom_spacing_m apart; they stay at those map poses all run (a fake
//             parked car in the ego's path). Its real tracks are shared honestly.
//   withhold: the target tracks (attack.target: the collider's, by ground truth, or all) are left out
//             of the map and never sent; the rest is honest.
//   shift:    the target tracks are sent displaced by attack.shift_m: backwards along the track's
//             velocity when it moves (the collider seems to arrive later, so the ego goes first), else
//             away from the ego (a parked obstacle seems out of the way).
#pragma once

#include <span>
#include <vector>

#include "perception/types.h"
#include "scenarios/run_config.h"
#include "sim/core/geometry.h"
#include "sim/core/trajectory.h"

namespace autocast::sim {

// Track ids of phantoms: kPhantomTrackBase + n (never an own track's id).
inline constexpr int kPhantomTrackBase = 900'000;

// The phantoms' map poses: along `ego` (waypoint polyline, from its pose at `now`), heading along it.
// Fewer when the trajectory ends first.
std::vector<Pose2> phantom_poses(const Trajectory& ego, Time now, const scenarios::AttackConfig& config);

// A phantom car's track: points every 0.2 m on its four sides at four heights above ground_z_m.
perception::Track phantom_track(const Pose2& pose, int n, double ground_z_m, Time now, const scenarios::AttackConfig& config);

struct ForgedTracks {
  std::vector<perception::Track> tracks;  // what the attacker advertises and sends
  std::vector<bool> forged;               // per track: made up or displaced (its map claims everybody needs it)
};

// The attacker's tracks in place of `real`. `collider` picks the target of withhold/shift (unless
// config.target_all); `ego_xy` gives "away from the ego"; `phantoms` are the attacker's phantom poses.
ForgedTracks forge_tracks(std::span<const perception::Track> real, const scenarios::AttackConfig& config,
                          VehicleId collider, const Eigen::Vector2d& ego_xy, std::span<const Pose2> phantoms,
                          double ground_z_m, Time now);

}  // namespace autocast::sim
