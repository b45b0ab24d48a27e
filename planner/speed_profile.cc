#include "planner/speed_profile.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/core/check.h"

namespace autocast::planner {

Resampled resample_path(const std::vector<PathPoint>& path, double spacing_m) {
  AC_CHECK(!path.empty());
  AC_CHECK(spacing_m > 0);
  Resampled r;
  r.poses.push_back(path.front().pose);
  r.s_m.push_back(0.0);
  r.curvature_1pm.push_back(path.front().curvature_1pm);
  const double total = path.back().s_m;
  std::size_t j = 0;
  for (int k = 1;; ++k) {
    double s = k * spacing_m;
    if (s > total - 1e-6) {
      if (total - r.s_m.back() < 1e-6) break;
      s = total;
    }
    while (j + 1 < path.size() && path[j + 1].s_m < s) ++j;
    const PathPoint& a = path[j];
    const PathPoint& b = path[std::min(j + 1, path.size() - 1)];
    const double span = b.s_m - a.s_m;
    const double u = span > 1e-9 ? std::clamp((s - a.s_m) / span, 0.0, 1.0) : 1.0;
    r.poses.push_back(Pose2{a.pose.x_m + u * (b.pose.x_m - a.pose.x_m), a.pose.y_m + u * (b.pose.y_m - a.pose.y_m),
                            wrap_angle(a.pose.heading_rad + u * wrap_angle(b.pose.heading_rad - a.pose.heading_rad))});
    r.s_m.push_back(s);
    r.curvature_1pm.push_back(b.curvature_1pm);
    if (s >= total) break;
  }
  return r;
}

void insert_waypoint_at(Resampled& r, double s) {
  if (r.s_m.size() < 2 || s <= r.s_m.front() || s >= r.s_m.back()) return;
  const auto it = std::upper_bound(r.s_m.begin(), r.s_m.end(), s);
  const std::size_t j = static_cast<std::size_t>(it - r.s_m.begin());  // r.s_m[j - 1] <= s < r.s_m[j]
  if (s - r.s_m[j - 1] < 1e-3 || r.s_m[j] - s < 1e-3) return;
  const double u = (s - r.s_m[j - 1]) / (r.s_m[j] - r.s_m[j - 1]);
  const Pose2& a = r.poses[j - 1];
  const Pose2& b = r.poses[j];
  const Pose2 q{a.x_m + u * (b.x_m - a.x_m), a.y_m + u * (b.y_m - a.y_m),
                wrap_angle(a.heading_rad + u * wrap_angle(b.heading_rad - a.heading_rad))};
  r.poses.insert(r.poses.begin() + static_cast<std::ptrdiff_t>(j), q);
  r.s_m.insert(r.s_m.begin() + static_cast<std::ptrdiff_t>(j), s);
  r.curvature_1pm.insert(r.curvature_1pm.begin() + static_cast<std::ptrdiff_t>(j), r.curvature_1pm[j]);
}

std::vector<double> speed_profile(const std::vector<double>& s, const std::vector<double>& kappa, double v0,
                                  std::optional<double> stop_s, std::optional<double> end_speed, const SpeedParams& p) {
  const std::size_t n = s.size();
  AC_CHECK(n >= 1 && kappa.size() == n);
  std::vector<double> cap(n, p.target_speed_mps);
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs(kappa[i]) > 1e-9) cap[i] = std::min(cap[i], std::sqrt(p.max_lateral_accel_mps2 / std::abs(kappa[i])));
    if (stop_s && s[i] >= *stop_s - 1e-9) cap[i] = 0.0;
  }
  if (end_speed) cap[n - 1] = std::min(cap[n - 1], *end_speed);
  // Backward pass: the planned stop decel from every cap, and exactly to 0 at the stop point itself
  // (which may fall between waypoints).
  for (std::size_t i = n - 1; i-- > 0;) {
    const double ds = s[i + 1] - s[i];
    cap[i] = std::min(cap[i], std::sqrt(cap[i + 1] * cap[i + 1] + 2 * p.stop_decel_mps2 * ds));
    if (stop_s && s[i] < *stop_s) cap[i] = std::min(cap[i], std::sqrt(2 * p.stop_decel_mps2 * (*stop_s - s[i])));
  }
  // Forward pass: accelerate at most at accel_mps2, brake at most at brake_mps2 (so an unavoidable
  // overshoot of the stop point shows in the plan rather than an impossible deceleration).
  std::vector<double> v(n);
  v[0] = std::max(0.0, v0);
  for (std::size_t i = 1; i < n; ++i) {
    const double ds = s[i] - s[i - 1];
    const double up = std::sqrt(v[i - 1] * v[i - 1] + 2 * p.accel_mps2 * ds);
    const double down = std::sqrt(std::max(0.0, v[i - 1] * v[i - 1] - 2 * p.brake_mps2 * ds));
    v[i] = std::max(down, std::min(up, cap[i]));
  }
  return v;
}

Trajectory make_trajectory(const Resampled& path, const std::vector<double>& v, Time now, const SpeedParams& p) {
  AC_CHECK(v.size() == path.poses.size());
  Trajectory t;
  t.waypoints.push_back(Waypoint{path.poses[0], now, v[0]});
  double time_s = 0.0;
  for (std::size_t i = 1; i < v.size(); ++i) {
    const double vs = v[i - 1] + v[i];
    if (vs <= 1e-9) break;  // standing still: the rest of the path is not reached
    time_s += 2 * (path.s_m[i] - path.s_m[i - 1]) / vs;
    t.waypoints.push_back(Waypoint{path.poses[i], now + Time::from_seconds(time_s), v[i]});
    if (v[i] <= 1e-9) break;
  }
  if (t.waypoints.back().speed_mps <= 1e-9) {
    Waypoint hold = t.waypoints.back();
    hold.time = hold.time + Time::from_seconds(p.hold_horizon_s);
    t.waypoints.push_back(hold);
  }
  return t;
}

std::vector<double> trajectory_s(const Trajectory& t) {
  std::vector<double> s(t.waypoints.size(), 0.0);
  for (std::size_t i = 1; i < s.size(); ++i)
    s[i] = s[i - 1] + (t.waypoints[i].pose.position() - t.waypoints[i - 1].pose.position()).norm();
  return s;
}

}  // namespace autocast::planner
