// One scenario actor driven by us: planner + controller. The run loop calls plan() every decision
// interval with the vehicle's tracks (own and, in autocast mode, received) and the trajectories it
// heard, step() every traffic step and applies the returned pose/speed to the SUMO actor. What the
// ego knew when (awareness, reaction time) is the run's bookkeeping: results/awareness.h.
// Deterministic: no randomness; same inputs in the same order give identical outputs.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "perception/types.h"
#include "planner/controller.h"
#include "planner/planner.h"
#include "sim/core/ids.h"
#include "sim/core/road_network.h"
#include "sim/core/status.h"
#include "sim/core/time.h"
#include "sim/core/world.h"

namespace autocast::planner {

struct AgentParams {
  bool avoid = true;  // false: ignore every object and trajectory, drive the route at target speed
  PlannerParams planner;
  ControllerParams controller;
  bool operator==(const AgentParams&) const = default;
};

class Agent {
 public:
  // route_lanes: SUMO lane ids in driving order; initial: the actor's state when it is handed to us.
  static Expected<Agent> create(const RoadNetwork& net, const std::vector<std::string>& route_lanes,
                                const VehicleState& initial, const AgentParams& params);
  Agent(Planner planner, const VehicleState& initial, const AgentParams& params);
  // Out of line: GCC 12 reports a false -Wmaybe-uninitialized on the disengaged optional<Conflict>
  // when this move is inlined; agent.cc silences it in one place.
  Agent(Agent&&) noexcept;
  Agent& operator=(Agent&&) noexcept;
  Agent(const Agent&) = default;
  Agent& operator=(const Agent&) = default;
  ~Agent();

  // Decision interval: re-plans from the current controller state.
  const Plan& plan(Time now, const std::vector<perception::Track>& tracks, const std::vector<ReceivedTrajectory>& received);
  // Traffic step: advances the controller by dt along the latest trajectory.
  ControlCommand step(Time dt);

  const Trajectory& trajectory() const { return plan_.trajectory; }  // to follow
  // What it announces (control plane): the nominal plan continued along the route until `until`.
  Trajectory intent(Time until) const;
  const Plan& last_plan() const { return plan_; }
  const ControllerState& state() const { return state_; }
  EgoState ego() const;
  const AgentParams& params() const { return params_; }
  // From the next plan on, drive at this speed (planner/arrival_sync.h sets it every interval).
  void set_target_speed(double mps) {
    planner_.set_target_speed(mps);
    params_.planner.speed.target_speed_mps = mps;
  }

 private:
  Planner planner_;
  Controller controller_;
  AgentParams params_;
  VehicleId id_;
  double length_m_, width_m_;
  ControllerState state_;
  Plan plan_;
};

}  // namespace autocast::planner
