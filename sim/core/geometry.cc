#include "sim/core/geometry.h"

#include <algorithm>
#include <limits>

namespace autocast {

double wrap_angle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

Eigen::Vector2d Pose2::to_world(const Eigen::Vector2d& body) const {
  const double c = std::cos(heading_rad), s = std::sin(heading_rad);
  return {x_m + c * body.x() - s * body.y(), y_m + s * body.x() + c * body.y()};
}

Eigen::Vector2d Pose2::to_body(const Eigen::Vector2d& world) const {
  const double c = std::cos(heading_rad), s = std::sin(heading_rad);
  const double dx = world.x() - x_m, dy = world.y() - y_m;
  return {c * dx + s * dy, -s * dx + c * dy};
}

Eigen::Isometry3d make_pose3(double x_m, double y_m, double z_m, double heading_rad) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(x_m, y_m, z_m));
  t.rotate(Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitZ()));
  return t;
}

std::array<Eigen::Vector2d, 4> OrientedBox2::corners() const {
  const Eigen::Vector2d f(std::cos(heading_rad), std::sin(heading_rad));
  const Eigen::Vector2d l(-f.y(), f.x());
  const Eigen::Vector2d hf = f * (length_m / 2), hl = l * (width_m / 2);
  return {center + hf + hl, center - hf + hl, center - hf - hl, center + hf - hl};
}

bool OrientedBox2::contains(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d f(std::cos(heading_rad), std::sin(heading_rad));
  const Eigen::Vector2d d = p - center;
  const double u = d.dot(f), v = d.x() * -f.y() + d.y() * f.x();
  return std::abs(u) <= length_m / 2 && std::abs(v) <= width_m / 2;
}

namespace {
// Projects the box onto axis and returns [min, max].
std::pair<double, double> project(const std::array<Eigen::Vector2d, 4>& c, const Eigen::Vector2d& axis) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& p : c) {
    const double t = p.dot(axis);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  return {lo, hi};
}
}  // namespace

bool boxes_intersect(const OrientedBox2& a, const OrientedBox2& b) {
  const auto ca = a.corners(), cb = b.corners();
  for (double h : {a.heading_rad, b.heading_rad}) {
    for (const auto& axis : {Eigen::Vector2d(std::cos(h), std::sin(h)), Eigen::Vector2d(-std::sin(h), std::cos(h))}) {
      const auto [alo, ahi] = project(ca, axis);
      const auto [blo, bhi] = project(cb, axis);
      if (ahi < blo || bhi < alo) return false;
    }
  }
  return true;
}

bool headings_across(double a, double b, double min_deg) {
  const double d = std::abs(wrap_angle(a - b));
  return d >= min_deg * kPi / 180.0 && d <= kPi - min_deg * kPi / 180.0;
}

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

namespace {
// A lower bound of box_distance: every point of a box lies within its circumradius of its centre.
double box_distance_lower_bound(const OrientedBox2& a, const OrientedBox2& b) {
  return (a.center - b.center).norm() - 0.5 * (std::hypot(a.length_m, a.width_m) + std::hypot(b.length_m, b.width_m));
}
}  // namespace

bool boxes_within(const OrientedBox2& a, const OrientedBox2& b, double gap) {
  return box_distance_lower_bound(a, b) <= gap && box_distance(a, b) <= gap;
}

bool boxes_nearer_than(const OrientedBox2& a, const OrientedBox2& b, double gap) {
  return box_distance_lower_bound(a, b) < gap && box_distance(a, b) < gap;
}

double box_distance(const OrientedBox2& a, const OrientedBox2& b) {
  if (boxes_intersect(a, b)) return 0.0;
  // Two disjoint convex polygons: the closest pair involves a vertex of one and an edge of the other.
  const auto ca = a.corners(), cb = b.corners();
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      best = std::min(best, point_segment_distance(ca[i], cb[j], cb[(j + 1) % 4]));
      best = std::min(best, point_segment_distance(cb[i], ca[j], ca[(j + 1) % 4]));
    }
  }
  return best;
}

}  // namespace autocast
