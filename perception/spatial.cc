#include "perception/spatial.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/core/check.h"

namespace autocast::perception {

bool segment_hits_box(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const OrientedBox2& b) {
  // Slab test in the box frame (Kay & Kajiya), segment parameter s in [0, 1].
  const Eigen::Vector2d f(std::cos(b.heading_rad), std::sin(b.heading_rad)), l(-f.y(), f.x());
  const Eigen::Vector2d o = p - b.center, d = q - p;
  const double org[2] = {o.dot(f), o.dot(l)}, dir[2] = {d.dot(f), d.dot(l)};
  const double half[2] = {b.length_m / 2, b.width_m / 2};
  double s0 = 0.0, s1 = 1.0;
  for (int a = 0; a < 2; ++a) {
    if (std::abs(dir[a]) < 1e-12) {
      if (std::abs(org[a]) > half[a]) return false;
      continue;
    }
    double t0 = (-half[a] - org[a]) / dir[a], t1 = (half[a] - org[a]) / dir[a];
    if (t0 > t1) std::swap(t0, t1);
    s0 = std::max(s0, t0);
    s1 = std::min(s1, t1);
    if (s0 > s1) return false;
  }
  return true;
}

KnownBox known_box(const DetectedObject& o, const Eigen::Vector2d& observer, double min_width_m) {
  KnownBox k{o.box, o.z_max_m};
  if (k.box.width_m < min_width_m) {
    const Eigen::Vector2d lat(-std::sin(k.box.heading_rad), std::cos(k.box.heading_rad));
    const double side = (k.box.center - observer).dot(lat) >= 0 ? 1.0 : -1.0;
    k.box.center += lat * side * (min_width_m - k.box.width_m) / 2;
    k.box.width_m = min_width_m;
  }
  return k;
}

bool in_shadow(const OrientedBox2& target, const OrientedBox2& occluder, const Eigen::Vector2d& p) {
  if (occluder.contains(p)) return false;
  for (const auto& c : target.corners())
    if (!segment_hits_box(p, c, occluder)) return false;
  return true;
}

namespace {

bool point_in_polygon(const Eigen::Vector2d& q, const std::vector<Eigen::Vector2d>& poly) {
  bool in = false;  // even-odd rule
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto& a = poly[i];
    const auto& b = poly[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x()) in = !in;
  }
  return in;
}

bool segments_cross(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  auto orient = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v, const Eigen::Vector2d& w) {
    return (v - u).x() * (w - u).y() - (v - u).y() * (w - u).x();
  };
  const double d1 = orient(p, q, a), d2 = orient(p, q, b), d3 = orient(a, b, p), d4 = orient(a, b, q);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

}  // namespace

bool in_shadow(const OrientedBox2& target, const MapOccluder& occ, const Eigen::Vector2d& p) {
  const auto& poly = occ.footprint;
  if (poly.size() < 3 || point_in_polygon(p, poly)) return false;
  for (const auto& c : target.corners()) {
    bool hit = point_in_polygon(c, poly);
    for (std::size_t i = 0; !hit && i < poly.size(); ++i) hit = segments_cross(p, c, poly[i], poly[(i + 1) % poly.size()]);
    if (!hit) return false;
  }
  return true;
}

namespace {

double nearest_distance(const OrientedBox2& b, const Eigen::Vector2d& p) {
  if (b.contains(p)) return 0.0;
  const auto c = b.corners();
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) d = std::min(d, point_segment_distance(p, c[i], c[(i + 1) % 4]));
  return d;
}

double farthest_distance(const OrientedBox2& b, const Eigen::Vector2d& p) {
  double d = 0;
  for (const auto& c : b.corners()) d = std::max(d, (c - p).norm());
  return d;
}

}  // namespace

bool visible(std::span<const KnownBox> known, std::size_t k, const ViewerSensor& j, const VisibilityConfig& config,
             std::span<const MapOccluder> map_occluders) {
  AC_CHECK_LT(k, known.size());
  const KnownBox& target = known[k];
  const double dk = nearest_distance(target.box, j.position);
  if (dk > j.range_m) return false;
  for (std::size_t o = 0; o < known.size(); ++o) {
    if (o == k) continue;
    const KnownBox& occ = known[o];
    if (!in_shadow(target.box, occ.box, j.position)) continue;
    if (config.use_heights && dk > 0) {
      // Height of the sight line to k's top, where it leaves the occluder's footprint.
      const double dof = farthest_distance(occ.box, j.position);
      const double line_z = j.z_m + (target.z_top_m - j.z_m) * std::min(1.0, dof / dk);
      if (line_z > occ.z_top_m) continue;  // j looks over the occluder
    }
    return false;
  }
  for (const auto& occ : map_occluders) {
    if (!in_shadow(target.box, occ, j.position)) continue;
    if (config.use_heights && dk > 0) {
      double dof = 0;
      for (const auto& v : occ.footprint) dof = std::max(dof, (v - j.position).norm());
      const double line_z = j.z_m + (target.z_top_m - j.z_m) * std::min(1.0, dof / dk);
      if (line_z > occ.z_top_m) continue;
    }
    return false;
  }
  return true;
}

std::vector<bool> visibility(std::span<const KnownBox> known, const ViewerSensor& j, const VisibilityConfig& config,
                             std::span<const MapOccluder> map_occluders) {
  std::vector<bool> out(known.size());
  for (std::size_t k = 0; k < known.size(); ++k) out[k] = visible(known, k, j, config, map_occluders);
  return out;
}

namespace {

// k's box over [dt - slack, dt + slack] along its velocity (clamped at now), bounded by a box aligned
// with the velocity: its extent along the motion grows by the distance covered in the window.
OrientedBox2 swept_box(const Track& k, double dt, double slack) {
  OrientedBox2 b = k.box;
  const double speed = k.velocity_mps.norm();
  if (slack <= 0 || speed < 1e-6) {
    b.center += k.velocity_mps * dt;
    return b;
  }
  const Eigen::Vector2d u = k.velocity_mps / speed, n(-u.y(), u.x());
  double lo_u = 1e300, hi_u = -1e300, lo_n = 1e300, hi_n = -1e300;
  for (const auto& c : b.corners()) {
    const Eigen::Vector2d r = c - b.center;
    lo_u = std::min(lo_u, r.dot(u)), hi_u = std::max(hi_u, r.dot(u));
    lo_n = std::min(lo_n, r.dot(n)), hi_n = std::max(hi_n, r.dot(n));
  }
  const double back = speed * std::max(0.0, dt - slack), ahead = speed * (dt + slack);
  lo_u += back, hi_u += ahead;
  const Eigen::Vector2d centre = b.center + u * (lo_u + hi_u) / 2 + n * (lo_n + hi_n) / 2;
  return OrientedBox2{centre, hi_u - lo_u, hi_n - lo_n, std::atan2(u.y(), u.x())};
}

}  // namespace

Relevance relevance(const Trajectory& tj, double j_length_m, double j_width_m, const Track& k, Time now,
                    const RelevanceConfig& c) {
  Relevance r;
  if (tj.empty()) return r;
  const int steps = static_cast<int>(std::ceil(c.horizon_s / c.step_s));
  for (int s = 0; s <= steps; ++s) {
    const double dt = s * c.step_s;
    const Time t = now + Time::from_seconds(dt);
    const Pose2 pj = tj.at(t);
    const OrientedBox2 bj{pj.position(), j_length_m + 2 * c.margin_m, j_width_m + 2 * c.margin_m, pj.heading_rad};
    if (boxes_intersect(bj, swept_box(k, dt, c.time_slack_s))) {
      r.can_collide = true;
      r.ttc_s = dt;
      r.inverse_ttc_ms = std::min(1.0, 1.0 / std::max(dt * 1000.0, 1e-300));
      return r;
    }
  }
  return r;
}

}  // namespace autocast::perception
