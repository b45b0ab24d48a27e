#include "sim/actor_plan.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/core/geometry.h"

namespace autocast::sim {
namespace {

constexpr double kKmh = 1.0 / 3.6;

std::vector<std::string> edges_of(const RoadNetwork& net, const std::vector<std::string>& lanes) {
  std::vector<std::string> edges;
  for (const auto& id : lanes)
    if (const Lane* l = net.find_lane(id); l && (edges.empty() || edges.back() != l->edge)) edges.push_back(l->edge);
  return edges;
}

// Distance from the lane centre at q to the nearest centre line of another (non-junction) lane: the
// sideways shift that puts a passing vehicle in the neighbouring lane.
double neighbour_lane_offset(const RoadNetwork& net, const std::string& own_lane, const Eigen::Vector2d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& l : net.lanes) {
    if (l.internal || l.id == own_lane) continue;
    std::vector<Eigen::Vector2d> pts;
    for (const auto& p : l.shape) pts.emplace_back(p.x(), p.y());
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) best = std::min(best, point_segment_distance(q, pts[i], pts[i + 1]));
  }
  return best;
}

}  // namespace

const ActorPlan* ScenarioPlan::find(const std::string& id) const {
  for (const auto& a : actors)
    if (a.id == id) return &a;
  return nullptr;
}

Expected<ScenarioPlan> plan_scenario(const scenarios::Scenario& sc, const RoadNetwork& net) {
  ScenarioPlan plan;
  const std::string file = sc.file.string();
  // Pass 1: paths, parked actors.
  for (const auto& spec : sc.actors) {
    ActorPlan a;
    a.id = spec.id;
    a.role = spec.role;
    a.vtype = spec.vtype;
    a.avoid = spec.avoid;
    a.sync_ego = spec.sync == "ego";
    a.edges = edges_of(net, spec.lanes);
    auto path = lane_chain_path(net, spec.lanes);
    if (!path) return Error{file + ": actor " + spec.id + ": " + path.error().message};
    a.path = *path;
    const double length = sc.find_vtype(spec.vtype)->length_m;
    if (spec.placement == scenarios::Placement::kStatic) {
      if (spec.lateral_m != 0.0) {  // the whole lane's centre line moved sideways
        PassManoeuvre side;
        side.ramp_m = 1.0;
        side.s_start_m = -2.0;
        side.s_end_m = a.path.length_m() + 2.0;
        side.offset_m = spec.lateral_m;
        a.path = shifted_path(a.path, side);
      }
      if (spec.past_end_m >= 0.0) {
        // Inside the junction: the path goes straight on from the end of its lane, the rear bumper
        // past_end_m beyond it.
        const Pose2 end = a.path.pose_at(a.path.length_m());
        const Eigen::Vector2d rear = end.position() + spec.past_end_m * end.forward();
        a.path = Path({rear - 1.0 * end.forward(), rear + (length + 1.0) * end.forward()});
      }
      const double front = spec.past_end_m >= 0.0 ? 1.0 + length
                           : spec.position_m >= 0 ? spec.position_m
                                                  : a.path.length_m() + spec.position_m;
      a.start_s_m = front - length / 2;
      if (a.start_s_m < 0 || front > a.path.length_m())
        return Error{file + ": actor " + spec.id + ": position_m = " + std::to_string(spec.position_m) +
                     " puts it off its lane (length " + std::to_string(a.path.length_m()) + " m)"};
      if (spec.heading_deg != 0.0) {
        // Begun to turn: the body swung about its rear bumper's centre; its path is then a straight
        // line along the turned body, so the pose at start_s_m is the turned one.
        const Pose2 q = a.path.pose_at(a.start_s_m);
        const Eigen::Vector2d rear = q.position() - length / 2 * q.forward();
        const double h = q.heading_rad + spec.heading_deg * kPi / 180.0;
        const Eigen::Vector2d dir(std::cos(h), std::sin(h));
        a.path = Path({rear, rear + length * dir});
        a.start_s_m = length / 2;
      }
    } else {
      a.speed_mps = spec.speed_kmh * kKmh;
    }
    plan.actors.push_back(std::move(a));
  }
  // Pass 2: overtaking shifts the path around the parked actor.
  for (std::size_t k = 0; k < sc.actors.size(); ++k) {
    const auto& spec = sc.actors[k];
    if (spec.overtake.empty()) continue;
    ActorPlan& a = plan.actors[k];
    const ActorPlan* obstacle = plan.find(spec.overtake);
    const double obstacle_len = sc.find_vtype(obstacle->vtype)->length_m;
    const double own_len = sc.find_vtype(a.vtype)->length_m;
    const Eigen::Vector2d centre = obstacle->path.point_at(obstacle->start_s_m);
    const double s_obstacle = a.path.project(centre);
    PassManoeuvre m;
    const scenarios::ActorTiming& timing = sc.config.actors;
    m.ramp_m = std::max(timing.overtake_min_ramp_m, timing.overtake_ramp_s * a.speed_mps);
    const double clearance = timing.overtake_clearance_m;
    if (spec.placement == scenarios::Placement::kBehind) {
      // Starts gap_m behind it; the lane change begins at the start at the latest.
      a.start_s_m = s_obstacle - obstacle_len / 2 - spec.gap_m - own_len / 2;
      m.ramp_m = std::min(m.ramp_m, s_obstacle - obstacle_len / 2 - own_len / 2 - clearance - a.start_s_m);
      if (a.start_s_m < 0 || m.ramp_m <= 0)
        return Error{file + ": actor " + spec.id + ": gap_m = " + std::to_string(spec.gap_m) + " behind " + spec.overtake +
                     " leaves no room to start (or to pull out with overtake clearance " + std::to_string(clearance) + " m)"};
    }
    m.s_start_m = s_obstacle - obstacle_len / 2 - own_len / 2 - clearance - m.ramp_m;
    m.s_end_m = s_obstacle + obstacle_len / 2 + own_len / 2 + clearance + m.ramp_m;
    m.offset_m = neighbour_lane_offset(net, spec.lanes.front(), a.path.point_at(s_obstacle));
    if (m.s_start_m < 0 || !std::isfinite(m.offset_m))
      return Error{file + ": actor " + spec.id + ": no room to overtake " + spec.overtake};
    a.path = shifted_path(a.path, m);
  }

  // Conflict point between the ego and the collider (the first of its stream).
  ActorPlan* ego = nullptr;
  ActorPlan* collider = nullptr;
  for (auto& a : plan.actors) {
    if (a.role == Role::kEgo && !ego) ego = &a;
    if (a.role == Role::kCollider && !collider) collider = &a;
  }
  const scenarios::ActorSpec* ego_spec = sc.find_actor(ego->id);
  if (sc.conflict == scenarios::ConflictKind::kAbeam) {
    const ActorPlan* passed = ego_spec->overtake.empty() ? nullptr : plan.find(ego_spec->overtake);
    if (!passed) return Error{file + ": conflict = \"abeam\" needs the ego to overtake an actor"};
    ego->conflict_s_m = ego->path.project(passed->path.point_at(passed->start_s_m));
    collider->conflict_s_m = collider->path.project(ego->path.point_at(ego->conflict_s_m));
  } else if (sc.conflict == scenarios::ConflictKind::kCrossing) {
    if (!ego->path.first_crossing(collider->path, ego->conflict_s_m, collider->conflict_s_m))
      return Error{file + ": the ego's and the collider's paths never cross (conflict = \"crossing\")"};
  } else {
    // Where the ego's body first enters the collider's lane: its left edge crosses the lane boundary,
    // halfway between the two lane centres.
    const double width = sc.find_vtype(ego->vtype)->width_m;
    const double lane_gap = neighbour_lane_offset(net, sc.find_actor(ego->id)->lanes.front(), ego->path.point_at(0));
    const double enter_offset = (lane_gap - width) / 2;
    const Path& p = ego->path;
    bool found = false;
    for (double s = 0; s < p.length_m(); s += 0.1) {
      const Eigen::Vector2d q = p.point_at(s);
      const double d_collider_lane = (collider->path.point_at(collider->path.project(q)) - q).norm();
      if (lane_gap - d_collider_lane >= enter_offset) {
        ego->conflict_s_m = s;
        collider->conflict_s_m = collider->path.project(q);
        found = true;
        break;
      }
    }
    if (!found) return Error{file + ": the ego never enters the collider's lane (conflict = \"lane_entry\")"};
  }
  plan.conflict_point = ego->path.point_at(ego->conflict_s_m);

  // Timing: start positions follow from speeds, ego_lead_s (or the ego's place behind the vehicle it
  // overtakes) and delta_s.
  const bool behind = ego_spec->placement == scenarios::Placement::kBehind;
  if (behind && ego->speed_mps <= 0) return Error{file + ": ego: place = \"behind\" needs a speed above 0"};
  const double lead = behind ? (ego->conflict_s_m - ego->start_s_m) / ego->speed_mps : sc.config.actors.ego_lead_s;
  const double delta = sc.config.actors.delta_s;
  plan.ego_conflict_time_s = lead;
  plan.collider_conflict_time_s = lead + delta;
  for (ActorPlan* a : {ego, collider}) {
    if (a == ego && behind) continue;  // placed by pass 2
    const double t = a == ego ? lead : lead + delta;
    a->start_s_m = a->conflict_s_m - a->speed_mps * t;
    if (a->start_s_m < 0)
      return Error{file + ": " + a->id + " would start " + std::to_string(-a->start_s_m) +
                   " m before the start of its first lane (reduce ego_lead_s, the speeds or |delta_s|)"};
    if (t < 0) return Error{file + ": delta_s = " + std::to_string(delta) + ": the collider would reach the conflict point before the run starts"};
  }
  // Entry into the collider's path: back from the conflict point while the ego's body overlaps the
  // area the collider's body sweeps (its boxes along its path within 20 m of its conflict point). A
  // stop inside it (the oncoming lane when overtaking, the crossing lane) leaves the ego in the
  // collider's way, so braking must begin before it.
  {
    const scenarios::VTypeSpec* ev = sc.find_vtype(ego->vtype);
    const scenarios::VTypeSpec* cv = sc.find_vtype(collider->vtype);
    std::vector<OrientedBox2> swept;
    for (double s = std::max(0.0, collider->conflict_s_m - 20.0); s <= std::min(collider->path.length_m(), collider->conflict_s_m + 20.0); s += 0.25) {
      const Pose2 q = collider->path.pose_at(s);
      swept.push_back(OrientedBox2{q.position(), cv->length_m, cv->width_m, q.heading_rad});
    }
    const auto inside = [&](double s) {
      const Pose2 q = ego->path.pose_at(s);
      const OrientedBox2 body{q.position(), ev->length_m, ev->width_m, q.heading_rad};
      return std::any_of(swept.begin(), swept.end(), [&](const OrientedBox2& b) { return boxes_intersect(body, b); });
    };
    double entry = ego->conflict_s_m;
    while (entry - 0.1 >= ego->start_s_m && inside(entry - 0.1)) entry -= 0.1;
    plan.ego_entry_time_s = (entry - ego->start_s_m) / ego->speed_mps;
  }
  // The collider's stream, at its speed, with no conflict point of its own (the run ends on the ego
  // and the first collider). Behind it: each car one length + gap_m behind the one ahead; those that
  // would start before the collider's first lane begins are left out (`count` is the most the stream
  // has). From a source (the reference's ActorSource, which sends the next car once the last is
  // gap_m from it): every car enters at the collider's start, one each gap_m / speed, at the first
  // decision interval from then (its planner starts there); none is left out.
  std::vector<bool> keep(plan.actors.size(), true);
  const Time interval = sc.config.run.decision_interval;
  for (std::size_t k = 0; k < sc.actors.size(); ++k) {
    const auto& spec = sc.actors[k];
    if (spec.follower == 0) continue;
    ActorPlan& a = plan.actors[k];
    a.path = collider->path;
    if (spec.source) {
      a.start_s_m = collider->start_s_m;
      // To the nanosecond first, so 20 m at 30 km/h is 2.4 s, not the next interval after 2.4000000000000004.
      const Time due = Time::from_seconds(spec.follower * spec.gap_m / a.speed_mps);
      a.enter = Time::from_ns((due.ns + interval.ns - 1) / interval.ns * interval.ns);
    } else {
      a.start_s_m = collider->start_s_m - spec.follower * (sc.find_vtype(a.vtype)->length_m + spec.gap_m);
    }
    keep[k] = a.start_s_m >= 0;
  }
  if (std::find(keep.begin(), keep.end(), false) != keep.end()) {
    std::vector<ActorPlan> kept;
    for (std::size_t k = 0; k < plan.actors.size(); ++k)
      if (keep[k]) kept.push_back(std::move(plan.actors[k]));
    plan.actors = std::move(kept);
  }
  return plan;
}

Expected<RouteLanes> route_lanes(const RoadNetwork& net, const std::string& lane, const std::vector<std::string>& edges) {
  const auto on_edge = [&](const std::string& edge) {
    std::vector<const Lane*> out;
    for (const auto& l : net.lanes)
      if (l.edge == edge) out.push_back(&l);
    return out;
  };
  // The connections of `from` into `edge`, in SUMO's link order.
  const auto links_into = [&](const Lane& from, const std::string& edge) {
    std::vector<const LaneLink*> out;
    for (const auto& k : from.links)
      if (const Lane* to = net.find_lane(k.to_lane); to && to->edge == edge) out.push_back(&k);
    return out;
  };
  if (edges.empty()) return Error{"route of lane " + lane + ": no edges"};
  const Lane* cur = net.find_lane(lane);
  if (cur && cur->internal) {  // inside a junction: start from the lane it leads to
    cur = cur->links.empty() ? nullptr : net.find_lane(cur->links.front().to_lane);
  }
  if (!cur || cur->edge != edges.front()) {
    const auto lanes = on_edge(edges.front());
    if (lanes.empty()) return Error{"route edge " + edges.front() + " is not in the network"};
    cur = lanes.front();
  }
  if (edges.size() > 1 && links_into(*cur, edges[1]).empty())
    for (const Lane* l : on_edge(edges.front()))
      if (!links_into(*l, edges[1]).empty()) {
        cur = l;
        break;
      }
  RouteLanes r;
  r.normal.push_back(cur->id);
  r.with_internal.push_back(cur->id);
  for (std::size_t i = 1; i < edges.size(); ++i) {
    if (links_into(*cur, edges[i]).empty()) {
      // A lane change on cur's edge: to the nearest of its lanes with a connection (SUMO's lane index
      // order is right to left), preferring one from which the edge after that is reachable too.
      const Lane* to = nullptr;
      int best = 0;
      for (const Lane* l : on_edge(cur->edge)) {
        const auto into = links_into(*l, edges[i]);
        if (into.empty() || l == cur) continue;
        bool onward = i + 1 >= edges.size();
        for (const LaneLink* k : into) onward = onward || !links_into(*net.find_lane(k->to_lane), edges[i + 1]).empty();
        const int score = std::abs(l->index - cur->index) + (onward ? 0 : 100);
        if (!to || score < best) to = l, best = score;
      }
      if (!to)
        return Error{"route: no lane of edge " + cur->edge + " has a connection to edge " + edges[i] +
                     " (the SUMO route is not drivable)"};
      cur = to;
      r.normal.push_back(cur->id);
      r.with_internal.push_back(cur->id);
    }
    const auto links = links_into(*cur, edges[i]);
    const LaneLink* pick = links.front();
    if (i + 1 < edges.size())
      for (const LaneLink* k : links)
        if (!links_into(*net.find_lane(k->to_lane), edges[i + 1]).empty()) {
          pick = k;
          break;
        }
    // The junction lanes of the connection (a left turn can pass an internal junction: two of them).
    std::string via = pick->via_lane;
    for (int guard = 0; !via.empty() && via != pick->to_lane && guard < 8; ++guard) {
      const Lane* internal = net.find_lane(via);
      if (!internal) break;
      r.with_internal.push_back(via);
      via = internal->links.empty() ? "" : internal->links.front().via_lane.empty() ? internal->links.front().to_lane
                                                                                    : internal->links.front().via_lane;
    }
    cur = net.find_lane(pick->to_lane);
    r.normal.push_back(cur->id);
    r.with_internal.push_back(cur->id);
  }
  return r;
}

}  // namespace autocast::sim
