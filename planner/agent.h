// One scenario actor driven by us: planner + controller + the outcome bookkeeping (§4.4.1 metrics).
// The run loop calls plan() every decision interval (100 ms) with the vehicle's tracks (own and,
// in autocast mode, received) and received trajectories, step() every traffic step (20 ms) and
// applies the returned pose/speed to the SUMO actor. The run loop also tells it the last moment it
// could have braked for the conflict point (set_last_brake_time, from the scenario's unreacting
// timing) for the reaction-time bookkeeping (metrics only: the planner never sees it).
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

// Awareness of the collider and the last moment braking could still avoid the conflict point.
struct AgentRecord {
  std::optional<Time> first_aware_own;     // first plan() with an own-sensor track of the collider
  std::optional<Time> first_aware_shared;  // first plan() with a received track of the collider
  std::optional<Time> last_brake_time;     // latest moment a brake_limit stop before the conflict point was possible
  std::optional<Time> first_aware() const;
  // last_brake_time - first_aware, clamped at 0 (aware too late); empty if either is unknown.
  std::optional<double> reaction_time_s() const;
  bool operator==(const AgentRecord&) const = default;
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

  // The vehicle whose tracks count as "aware of the collider" (Track::truth_vehicle).
  void set_collider(VehicleId collider) { collider_ = collider; }

  // Decision interval: re-plans from the current controller state.
  const Plan& plan(Time now, const std::vector<perception::Track>& tracks, const std::vector<ReceivedTrajectory>& received);
  // Traffic step: advances the controller by dt along the latest trajectory.
  ControlCommand step(Time dt);
  // The chapter's "last possible moment before it can start braking" (reaction time = this - first awareness).
  void set_last_brake_time(Time t) { record_.last_brake_time = t; }

  const Trajectory& trajectory() const { return plan_.trajectory; }  // to broadcast
  const Plan& last_plan() const { return plan_; }
  const ControllerState& state() const { return state_; }
  EgoState ego() const;
  const AgentRecord& record() const { return record_; }
  const AgentParams& params() const { return params_; }

 private:
  Planner planner_;
  Controller controller_;
  AgentParams params_;
  VehicleId id_;
  double length_m_, width_m_;
  ControllerState state_;
  Plan plan_;
  VehicleId collider_;
  AgentRecord record_;
};

}  // namespace autocast::planner
