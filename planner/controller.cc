#include "planner/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace autocast::planner {

TrajectoryProjection project_on(const Trajectory& t, const Eigen::Vector2d& p) {
  TrajectoryProjection best{0.0, std::numeric_limits<double>::infinity()};
  if (t.empty()) return best;
  if (t.waypoints.size() == 1) return {0.0, (p - t.waypoints[0].pose.position()).norm()};
  double s = 0.0;
  for (std::size_t i = 0; i + 1 < t.waypoints.size(); ++i) {
    const Eigen::Vector2d a = t.waypoints[i].pose.position(), ab = t.waypoints[i + 1].pose.position() - a;
    const double len = ab.norm();
    if (len < 1e-9) {
      const double d = (p - a).norm();
      if (d < best.lateral_m) best = {s, d};
      continue;
    }
    const double u = std::clamp((p - a).dot(ab) / (len * len), 0.0, 1.0);
    const double d = (a + u * ab - p).norm();
    if (d < best.lateral_m - 1e-12) best = {s + u * len, d};
    s += len;
  }
  return best;
}

SpeedReference speed_reference(const Trajectory& t, double s_m) {
  if (t.empty()) return {};
  double s = 0.0;
  for (std::size_t i = 0; i + 1 < t.waypoints.size(); ++i) {
    const Waypoint& a = t.waypoints[i];
    const Waypoint& b = t.waypoints[i + 1];
    const double len = (b.pose.position() - a.pose.position()).norm();
    if (len < 1e-9) continue;
    if (s_m < s + len) {
      const double u = std::clamp((s_m - s) / len, 0.0, 1.0);
      const double va2 = a.speed_mps * a.speed_mps, vb2 = b.speed_mps * b.speed_mps;
      return {std::sqrt(std::max(0.0, va2 + u * (vb2 - va2))), (vb2 - va2) / (2 * len)};
    }
    s += len;
  }
  return {t.waypoints.back().speed_mps, 0.0};
}

namespace {
// The point at arc length s on the polyline, extended straight past its end.
Eigen::Vector2d point_along(const Trajectory& t, double s_m) {
  double s = 0.0;
  Eigen::Vector2d dir(std::cos(t.waypoints.front().pose.heading_rad), std::sin(t.waypoints.front().pose.heading_rad));
  for (std::size_t i = 0; i + 1 < t.waypoints.size(); ++i) {
    const Eigen::Vector2d a = t.waypoints[i].pose.position(), ab = t.waypoints[i + 1].pose.position() - a;
    const double len = ab.norm();
    if (len < 1e-9) continue;
    dir = ab / len;
    if (s_m <= s + len) return a + (s_m - s) * dir;
    s += len;
  }
  return t.waypoints.back().pose.position() + std::max(0.0, s_m - s) * dir;
}
}  // namespace

ControllerState Controller::step(const ControllerState& st, const Trajectory& traj, double dt) const {
  const ControllerParams& P = params_;
  const double half_wb = P.wheelbase_m / 2;
  const Eigen::Vector2d f = st.pose.forward();
  const Eigen::Vector2d rear = st.pose.position() - half_wb * f;

  double steer_des = st.steer_rad;
  double accel = -P.max_brake_mps2;
  if (!traj.empty()) {
    const TrajectoryProjection pr = project_on(traj, st.pose.position());
    // Pure pursuit from the rear axle toward the point one look-ahead beyond the projection.
    const double ld_path = std::max(P.lookahead_min_m, P.lookahead_time_s * st.speed_mps);
    const Eigen::Vector2d target = point_along(traj, pr.s_m + ld_path);
    const Pose2 rear_pose{rear.x(), rear.y(), st.pose.heading_rad};
    const Eigen::Vector2d tb = rear_pose.to_body(target);
    const double ld = tb.norm();
    if (ld > 1e-6) {
      double kappa = 2.0 * tb.y() / (ld * ld);  // = 2 sin(alpha) / ld
      if (st.speed_mps > 0.5) {
        const double kcap = P.max_lateral_accel_mps2 / (st.speed_mps * st.speed_mps);
        kappa = std::clamp(kappa, -kcap, kcap);
      }
      steer_des = std::atan(kappa * P.wheelbase_m);
    }
    const SpeedReference ref = speed_reference(traj, pr.s_m);
    accel = ref.accel_mps2 + P.speed_gain_per_s * (ref.speed_mps - st.speed_mps);
    // Proportional control only approaches zero; at a planned standstill, finish the stop.
    if (ref.speed_mps <= 1e-6 && ref.accel_mps2 <= 0.0 && st.speed_mps < 0.2) accel = -P.max_brake_mps2;
  }
  accel = std::clamp(accel, -P.max_brake_mps2, P.max_accel_mps2);
  const double dmax = P.max_steer_rate_radps * dt;
  double steer = st.steer_rad + std::clamp(steer_des - st.steer_rad, -dmax, dmax);
  steer = std::clamp(steer, -P.max_steer_rad, P.max_steer_rad);

  ControllerState out = st;
  out.steer_rad = steer;
  double v1 = st.speed_mps + accel * dt;
  double dist;
  if (v1 < 0.0) {  // comes to rest within the step
    dist = accel < 0 ? st.speed_mps * st.speed_mps / (-2 * accel) : 0.0;
    v1 = 0.0;
    out.accel_mps2 = dt > 0 ? -st.speed_mps / dt : 0.0;
  } else {
    dist = 0.5 * (st.speed_mps + v1) * dt;
    out.accel_mps2 = accel;
  }
  out.speed_mps = v1;
  // Kinematic bicycle about the rear axle: an arc of curvature tan(steer) / wheelbase.
  const double k = std::tan(steer) / P.wheelbase_m;
  const double h0 = st.pose.heading_rad;
  Eigen::Vector2d r1;
  double h1;
  if (std::abs(k) < 1e-9) {
    r1 = rear + dist * f;
    h1 = h0;
  } else {
    h1 = h0 + k * dist;
    r1 = rear + Eigen::Vector2d((std::sin(h1) - std::sin(h0)) / k, -(std::cos(h1) - std::cos(h0)) / k);
  }
  h1 = wrap_angle(h1);
  const Eigen::Vector2d c1 = r1 + half_wb * Eigen::Vector2d(std::cos(h1), std::sin(h1));
  out.pose = Pose2{c1.x(), c1.y(), h1};
  return out;
}

}  // namespace autocast::planner
