#include "planner/agent.h"

#include <algorithm>
#include <cmath>

namespace autocast::planner {

std::optional<Time> AgentRecord::first_aware() const {
  if (first_aware_own && first_aware_shared) return std::min(*first_aware_own, *first_aware_shared);
  return first_aware_own ? first_aware_own : first_aware_shared;
}

std::optional<double> AgentRecord::reaction_time_s() const {
  const auto a = first_aware();
  if (!a || !last_brake_time) return std::nullopt;
  return std::max(0.0, (*last_brake_time - *a).seconds());
}

Expected<Agent> Agent::create(const RoadNetwork& net, const std::vector<std::string>& route_lanes,
                              const VehicleState& initial, const AgentParams& params) {
  auto ref = ReferencePath::from_lanes(net, route_lanes);
  if (!ref) return ref.error();
  auto planner = Planner::create(net, std::move(*ref), params.planner);
  if (!planner) return planner.error();
  return Agent(std::move(*planner), initial, params);
}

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
  if (collider_.valid()) {
    for (const auto& t : tracks) {
      if (t.truth_vehicle != collider_) continue;
      auto& slot = t.shared ? record_.first_aware_shared : record_.first_aware_own;
      if (!slot) slot = now;
    }
  }
  // avoid = false: the actor drives its route as if alone (the reference's left-turn collider).
  plan_ = params_.avoid ? planner_.plan(now, ego(), tracks, received) : planner_.plan(now, ego(), {}, {});
  if (collider_.valid() && plan_.conflict && plan_.conflict->truth_vehicle == collider_ && !record_.first_reaction)
    record_.first_reaction = now;
  return plan_;
}

ControlCommand Agent::step(Time dt) {
  state_ = controller_.step(state_, plan_.trajectory, dt.seconds());
  return ControlCommand{state_.pose, state_.speed_mps};
}

void Agent::observe_collider(Time now, const VehicleState& collider) {
  if (brake_frozen_ || plan_.path.points.size() < 2) return;
  // The collider's constant-velocity path over the prediction horizon, as boxes.
  const ConflictParams& cp = params_.planner.conflict;
  std::vector<OrientedBox2> boxes;
  const int n = static_cast<int>(std::llround(cp.horizon_s / cp.step_s));
  for (int k = 0; k <= n; ++k) {
    OrientedBox2 b = collider.box();
    b.center += collider.pose.forward() * (collider.speed_mps * k * cp.step_s);
    boxes.push_back(b);
  }
  // First point of the ego's current path whose box comes within the conflict margin of that path.
  const auto& pts = plan_.path.points;
  std::optional<double> s_conflict;
  const double reach = cp.margin_m + std::hypot(length_m_, width_m_) / 2 + std::hypot(collider.length_m, collider.width_m) / 2;
  for (const auto& p : pts) {
    const OrientedBox2 eb{p.pose.position(), length_m_, width_m_, p.pose.heading_rad};
    for (const auto& b : boxes) {
      if ((b.center - eb.center).norm() > reach) continue;
      if (box_distance(eb, b) <= cp.margin_m) {
        s_conflict = p.s_m;
        break;
      }
    }
    if (s_conflict) break;
  }
  if (!s_conflict) return;
  // Progress of the ego along that path since it was planned.
  double s_ego = 0.0, best = 1e18;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double d = point_segment_distance(state_.pose.position(), pts[i].pose.position(), pts[i + 1].pose.position());
    if (d < best) best = d, s_ego = pts[i].s_m;
  }
  const double d = *s_conflict - s_ego;
  record_.conflict_distance_m = d;
  const double v = state_.speed_mps;
  const double b = params_.controller.max_brake_mps2;
  if (v > 0.1) {
    const double slack = d - v * v / (2 * b);
    // At constant speed, braking at the limit must begin within slack / v seconds.
    if (slack >= 0) record_.last_brake_time = now + Time::from_seconds(slack / v);
    else if (!record_.last_brake_time) record_.last_brake_time = now;
  }
  // Once the ego brakes for the collider (or stands), the estimate made before is the answer.
  if (record_.first_reaction || v <= 0.1) brake_frozen_ = record_.last_brake_time.has_value();
}

}  // namespace autocast::planner
