#include "planner/agent.h"

#include <algorithm>
#include <cmath>

namespace autocast::planner {

// GCC 12 at -O3 reports the moved Planner's std::optional member as maybe uninitialised (a false
// positive, GCC bug 80635); it is engaged only through its assignment in Planner::plan.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
Expected<Agent> Agent::create(const RoadNetwork& net, const std::vector<std::string>& route_lanes,
                              const VehicleState& initial, const AgentParams& params) {
  AC_ASSIGN_OR_RETURN(ReferencePath ref, ReferencePath::from_lanes(net, route_lanes, lane_change_length_m(params.planner)));
  AC_ASSIGN_OR_RETURN(Planner planner, Planner::create(net, std::move(ref), params.planner));
  return Agent(std::move(planner), initial, params);
}
#pragma GCC diagnostic pop

Agent::Agent(Planner planner, const VehicleState& initial, const AgentParams& params)
    : planner_(std::move(planner)),
      controller_(params.controller),
      params_(params),
      id_(initial.id),
      length_m_(initial.length_m),
      width_m_(initial.width_m) {
  state_.pose = initial.pose;
  state_.speed_mps = initial.speed_mps;
}

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive, see agent.h
Agent::Agent(Agent&&) noexcept = default;
Agent& Agent::operator=(Agent&&) noexcept = default;
Agent::~Agent() = default;
#pragma GCC diagnostic pop

EgoState Agent::ego() const { return EgoState{id_, state_.pose, state_.speed_mps, length_m_, width_m_}; }

const Plan& Agent::plan(Time now, const std::vector<perception::Track>& tracks,
                        const std::vector<ReceivedTrajectory>& received) {
  // avoid = false: the actor drives its route as if alone (the reference's left-turn collider).
  plan_ = params_.avoid ? planner_.plan(now, ego(), tracks, received) : planner_.plan(now, ego(), {}, {});
  return plan_;
}

Trajectory Agent::intent(Time until) const {
  return continue_along_route(plan_.nominal, planner_.route(), until, params_.planner.speed.waypoint_spacing_m);
}

ControlCommand Agent::step(Time dt) {
  state_ = controller_.step(state_, plan_.trajectory, dt.seconds());
  return ControlCommand{state_.pose, state_.speed_mps};
}

}  // namespace autocast::planner
