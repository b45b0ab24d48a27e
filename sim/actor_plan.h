// Where each scenario actor starts, the path it follows and how fast, derived from the scenario's
// timing parameters and the network (no hand-placed start positions): the unreacting ego reaches
// the conflict point ego_lead_s after the start, the collider delta_s after the ego.
#pragma once

#include <string>
#include <vector>

#include "scenarios/scenario.h"
#include "sim/core/road_network.h"
#include "sim/core/status.h"
#include "sim/path.h"

namespace autocast::sim {

struct ActorPlan {
  std::string id;
  Role role = Role::kBackground;
  std::string vtype;
  std::vector<std::string> edges;  // SUMO route
  Path path;                       // centre-of-body path
  double start_s_m = 0.0;          // where the body centre starts along the path
  double speed_mps = 0.0;          // scripted speed (0 for parked actors)
  double conflict_s_m = -1.0;      // arc length of the conflict point (ego and collider), else -1
  bool avoid = true;
};

struct ScenarioPlan {
  std::vector<ActorPlan> actors;   // in scenario order
  Eigen::Vector2d conflict_point{0, 0};
  double ego_conflict_time_s = 0.0;       // when the unreacting ego reaches it
  double collider_conflict_time_s = 0.0;  // = ego time + delta_s
  const ActorPlan* find(const std::string& id) const;
};

Expected<ScenarioPlan> plan_scenario(const scenarios::Scenario& sc, const RoadNetwork& net);

}  // namespace autocast::sim
