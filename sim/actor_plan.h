// Where each scenario actor starts, the path it follows and how fast, derived from the scenario's
// timing parameters and the network (no hand-placed start positions): the unreacting ego reaches
// the conflict point ego_lead_s after the start, the collider delta_s after the ego. A collider
// stream holds as many of its `count` cars as fit on the collider's first lane behind it (the road
// starts where the network does); the plan leaves out the rest.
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
  bool sync_ego = false;           // its speed follows the ego's predicted arrival (ActorSpec::sync)
  // When it enters the world at start_s_m (a source's stream car), on the decision-interval grid;
  // before that it is nowhere. 0: there from the start.
  Time enter{};
};

struct ScenarioPlan {
  std::vector<ActorPlan> actors;   // in scenario order
  Eigen::Vector2d conflict_point{0, 0};
  double ego_conflict_time_s = 0.0;       // when the unreacting ego reaches it
  // When the unreacting ego's body first enters the collider's path (its lane strip), on the way to
  // the conflict point: the ego's last braking moment is reckoned from here.
  double ego_entry_time_s = 0.0;
  double collider_conflict_time_s = 0.0;  // = ego time + delta_s
  const ActorPlan* find(const std::string& id) const;
};

Expected<ScenarioPlan> plan_scenario(const scenarios::Scenario& sc, const RoadNetwork& net);

// The lanes a SUMO vehicle drives along its route: from `lane` (where it is), one lane per edge of
// `edges` (its route from its current edge on), each reached by a connection of the previous one
// (the first in SUMO's link order, preferring one from which the edge after is reachable). A start
// lane without a connection to the next edge is swapped for one of its edge's lanes that has one (a
// vehicle that just departed). Later, where the lane reached has no connection to the next edge, the
// route changes lane on that edge, to the nearest lane that has one: both lanes are listed, one after
// the other (planner::ReferencePath::from_lanes plans the change over the edge's first metres).
// `normal` has the edges' lanes (sim::lane_chain_path's input), `with_internal` also the junction
// lanes between them, in driving order (planner::Agent's route).
struct RouteLanes {
  std::vector<std::string> normal;
  std::vector<std::string> with_internal;
};
Expected<RouteLanes> route_lanes(const RoadNetwork& net, const std::string& lane, const std::vector<std::string>& edges);

}  // namespace autocast::sim
