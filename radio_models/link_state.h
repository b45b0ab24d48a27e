// Which propagation state (LOS / NLOSv / NLOS) a link is in: from the scene geometry through the
// LineOfSightQuery interface (sim/core/line_of_sight.h), or from the TR 37.885 LOS-probability
// models when no scene is available (channel.md §1b, as coded in ns-3's
// probabilistic-v2v-channel-condition-model.cc).
#pragma once

#include <Eigen/Core>

#include "radio_models/pathloss.h"
#include "sim/core/line_of_sight.h"

namespace autocast::radio {

// Link state plus, for NLOSv, the tallest blocker's height (decides the blocker-loss case).
struct LinkGeometry {
  LinkState state = LinkState::kLos;
  double blocker_height_m = 0.0;
  bool operator==(const LinkGeometry&) const = default;
};

// Clear -> LOS; a vehicle in the way -> NLOSv with its height; a building -> NLOS.
LinkGeometry link_geometry_from(const LineOfSight& los);
LinkGeometry query_link_geometry(const LineOfSightQuery& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

enum class LosEnvironment { kHighway, kUrban };
enum class VehicleDensity { kLow, kMedium, kHigh };

struct StateProbabilities {
  double los = 1.0;
  double nlosv = 0.0;
  double nlos = 0.0;
  bool operator==(const StateProbabilities&) const = default;
};

// TR 37.885 LOS / NLOSv / NLOS probabilities at 2D distance d (channel.md §1b table). Highway
// quadratics are held at their vertex value beyond the vertex (P_LOS must not rise with distance).
StateProbabilities tr37885_state_probabilities(LosEnvironment env, VehicleDensity density, double d2d_m);

// Maps a uniform u in [0,1) to a state: [0, P_LOS) LOS, then NLOSv, then NLOS. A link that keeps its
// own u gets a state that changes only when its distance does.
LinkState state_from_uniform(const StateProbabilities& p, double u);

}  // namespace autocast::radio
