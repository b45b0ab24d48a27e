#include "planner/conflict.h"

#include <algorithm>
#include <cmath>

#include "sim/core/check.h"

namespace autocast::planner {

namespace {
double pass_time_s(double speed_mps, const ConflictParams& p) {
  return speed_mps > 1e-6 ? std::min(p.max_pass_time_s, p.pass_length_m / speed_mps) : p.max_pass_time_s;
}
int steps(const ConflictParams& p) { return static_cast<int>(std::llround(p.horizon_s / p.step_s)); }
}  // namespace

PredictedObject predict_track(const perception::Track& t, Time now, const ConflictParams& p) {
  PredictedObject o;
  o.truth_vehicle = t.truth_vehicle;
  o.shared = t.shared;
  o.track = t.id;
  const double stale_s = std::max(0.0, t.shared ? t.age.seconds() : (now - t.last_update).seconds());
  const double speed = t.velocity_mps.norm();
  OrientedBox2 b = t.box;
  Eigen::Vector2d velocity = t.velocity_mps;
  if (speed > 1e-6) {
    // A vehicle moves along its body axis: when the estimated velocity is within 45 degrees of the
    // box's axis (either way), it is taken along that axis. A partly seen car's centre drifts
    // sideways while more of it comes into view, and that sideways velocity would otherwise predict
    // it cutting diagonally across the ego's lane.
    const double v_heading = std::atan2(velocity.y(), velocity.x());
    double axis = t.box.heading_rad;
    if (std::abs(wrap_angle(v_heading - axis)) > kPi / 2) axis += kPi;
    if (std::abs(wrap_angle(v_heading - axis)) < kPi / 4) velocity = speed * Eigen::Vector2d(std::cos(axis), std::sin(axis));
    b.heading_rad = std::atan2(velocity.y(), velocity.x());
  }
  for (int k = 0; k <= steps(p); ++k) {
    const double dt = stale_s + k * p.step_s;
    OrientedBox2 bk = b;
    bk.center = t.box.center + velocity * dt;
    o.boxes.push_back(bk);
    o.times.push_back(now + Time::from_seconds(k * p.step_s));
    o.speeds_mps.push_back(speed);
  }
  return o;
}

PredictedObject predict_trajectory(const Trajectory& t, VehicleId sender, double length_m, double width_m, Time now,
                                   const ConflictParams& p) {
  AC_CHECK(!t.empty());
  PredictedObject o;
  o.truth_vehicle = sender;
  o.shared = true;
  for (int k = 0; k <= steps(p); ++k) {
    const Time tk = now + Time::from_seconds(k * p.step_s);
    const Pose2 q = t.at(tk);
    o.boxes.push_back(OrientedBox2{q.position(), length_m, width_m, q.heading_rad});
    o.times.push_back(tk);
    // Speed from the waypoint pair around tk (0 outside the trajectory's span: held at its ends).
    double v = 0.0;
    if (tk > t.waypoints.front().time && tk < t.waypoints.back().time) {
      auto it = std::upper_bound(t.waypoints.begin(), t.waypoints.end(), tk,
                                 [](Time x, const Waypoint& w) { return x < w.time; });
      v = 0.5 * (it->speed_mps + (it - 1)->speed_mps);
    }
    o.speeds_mps.push_back(v);
  }
  return o;
}

namespace {

// Onset between waypoint i - 1 and i against box ob, so the stop point does not creep with the ~1 m
// waypoint grid: the first of 10 sub-steps whose box comes within the margin.
void refine_onset(const Trajectory& ego, const std::vector<double>& ego_s, std::size_t i, double length_m,
                  double width_m, const OrientedBox2& ob, double margin_m, Conflict& c) {
  if (i == 0) return;
  const Waypoint& a = ego.waypoints[i - 1];
  const Waypoint& w = ego.waypoints[i];
  for (int q = 1; q < 10; ++q) {
    const double u = q / 10.0;
    const Eigen::Vector2d pos = a.pose.position() + u * (w.pose.position() - a.pose.position());
    const double h = a.pose.heading_rad + u * wrap_angle(w.pose.heading_rad - a.pose.heading_rad);
    if (box_distance(OrientedBox2{pos, length_m, width_m, h}, ob) <= margin_m) {
      c.s_m = ego_s[i - 1] + u * (ego_s[i] - ego_s[i - 1]);
      c.point = pos;
      return;
    }
  }
}

}  // namespace

std::optional<Conflict> first_conflict(const Trajectory& ego, const std::vector<double>& ego_s, double ego_length_m,
                                       double ego_width_m, const std::vector<PredictedObject>& objects,
                                       const ConflictParams& p) {
  AC_CHECK(ego_s.size() == ego.waypoints.size());
  if (ego.empty() || objects.empty()) return std::nullopt;
  const Time t0 = ego.waypoints.front().time;
  const Time t_end = t0 + Time::from_seconds(p.horizon_s + p.max_pass_time_s);
  const double ego_half_diag = 0.5 * std::hypot(ego_length_m, ego_width_m);
  std::optional<Conflict> best;
  for (std::size_t j = 0; j < objects.size(); ++j) {
    const PredictedObject& o = objects[j];
    // A crossing zone: consecutive ego waypoints whose box comes within the margin of the object's
    // predicted path at any time. The zone conflicts when some of those encounters also overlap in
    // time; the onset is then the zone's entry, so the ego stops before the other's whole path, not
    // only before the part the other is predicted to cover inside the time window.
    std::optional<Conflict> zone;
    bool in_time = false;
    for (std::size_t i = 0; i < ego.waypoints.size(); ++i) {
      const Waypoint& w = ego.waypoints[i];
      if (best && !zone && ego_s[i] >= best->s_m) break;  // a later zone cannot start earlier
      const bool past_end = w.time > t_end;
      bool near = false;
      if (!past_end) {
        const OrientedBox2 eb{w.pose.position(), ego_length_m, ego_width_m, w.pose.heading_rad};
        const double pe = pass_time_s(w.speed_mps, p);
        for (std::size_t k = 0; k < o.boxes.size(); ++k) {
          const OrientedBox2& ob = o.boxes[k];
          const double reach = p.margin_m + ego_half_diag + 0.5 * std::hypot(ob.length_m, ob.width_m);
          if ((ob.center - eb.center).squaredNorm() > reach * reach) continue;
          if (box_distance(eb, ob) > p.margin_m) continue;
          if (!near && !zone) {
            zone = Conflict{i, ego_s[i], w.pose.position(), w.time, o.times[k], j, o.truth_vehicle};
            refine_onset(ego, ego_s, i, ego_length_m, ego_width_m, ob, p.margin_m, *zone);
          }
          near = true;
          const double window = 0.5 * (pe + pass_time_s(o.speeds_mps[k], p)) + p.time_margin_s;
          if (std::abs((o.times[k] - w.time).seconds()) <= window) {
            if (!in_time) zone->other_time = o.times[k];
            in_time = true;
            break;
          }
        }
      }
      if (near) continue;
      if (zone && in_time) break;  // the zone ended with a conflict in it
      zone.reset();
      if (past_end) break;
    }
    if (zone && in_time && (!best || zone->s_m < best->s_m)) best = zone;
  }
  return best;
}

}  // namespace autocast::planner
