#include "planner/reference_path.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/core/check.h"

namespace autocast::planner {

ReferencePath::ReferencePath(std::vector<Eigen::Vector2d> points, std::vector<double> widths_m) {
  AC_CHECK(!widths_m.empty());
  const bool one_width = widths_m.size() == 1;
  AC_CHECK(one_width || widths_m.size() + 1 == points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    // Drop repeated points: zero-length segments have no direction.
    if (!points_.empty() && (points[i] - points_.back()).norm() < 1e-6) continue;
    if (!points_.empty()) widths_.push_back(one_width ? widths_m[0] : widths_m[i - 1]);
    points_.push_back(points[i]);
  }
  AC_CHECK_MSG(points_.size() >= 2, "a reference path needs two distinct points");
  s_.assign(points_.size(), 0.0);
  for (std::size_t i = 1; i < points_.size(); ++i) s_[i] = s_[i - 1] + (points_[i] - points_[i - 1]).norm();
}

namespace {
Eigen::Vector2d xy(const Eigen::Vector3d& p) { return {p.x(), p.y()}; }
}  // namespace

Expected<ReferencePath> ReferencePath::from_lanes(const RoadNetwork& net, const std::vector<std::string>& lane_ids) {
  if (lane_ids.empty()) return Error{"planner route: empty lane list, expected at least one lane id"};
  std::vector<Eigen::Vector2d> pts;
  std::vector<double> widths;
  auto append = [&](const Lane& lane) {
    for (const auto& p : lane.shape) {
      const Eigen::Vector2d q = xy(p);
      if (!pts.empty()) {
        if ((q - pts.back()).norm() < 1e-6) continue;
        widths.push_back(lane.width_m);
      }
      pts.push_back(q);
    }
  };
  const Lane* prev = nullptr;
  for (const auto& id : lane_ids) {
    const Lane* lane = net.find_lane(id);
    if (lane == nullptr) return Error{"planner route: lane '" + id + "' is not in the road network"};
    if (lane->shape.size() < 2) return Error{"planner route: lane '" + id + "' has fewer than two shape points"};
    if (prev != nullptr && !lane->internal && !prev->internal) {
      const Eigen::Vector2d a = xy(prev->shape.back()), b = xy(lane->shape.front());
      if ((a - b).norm() > 0.5) {
        // Find the junction lane that connects the two (SUMO ":junction_k_i" lanes).
        const Lane* best = nullptr;
        double best_err = 2.0;  // metres; endpoints of connectors match within SUMO's rounding
        for (const auto& c : net.lanes) {
          if (!c.internal || c.shape.size() < 2) continue;
          const double err = (xy(c.shape.front()) - a).norm() + (xy(c.shape.back()) - b).norm();
          if (err < best_err) best_err = err, best = &c;
        }
        if (best != nullptr) append(*best);
      }
    }
    append(*lane);
    prev = lane;
  }
  if (pts.size() < 2) return Error{"planner route: lanes give fewer than two distinct points"};
  return ReferencePath(std::move(pts), std::move(widths));
}

std::size_t ReferencePath::segment_at(double s_m) const {
  AC_CHECK(!empty());
  auto it = std::upper_bound(s_.begin(), s_.end(), s_m);
  const std::size_t i = it == s_.begin() ? 0 : static_cast<std::size_t>(it - s_.begin()) - 1;
  return std::min(i, points_.size() - 2);
}

Eigen::Vector2d ReferencePath::point_at(double s_m) const {
  const std::size_t i = segment_at(s_m);
  const double len = s_[i + 1] - s_[i];
  const double u = std::clamp((s_m - s_[i]) / len, 0.0, 1.0);
  return points_[i] + u * (points_[i + 1] - points_[i]);
}

double ReferencePath::heading_at(double s_m) const {
  const std::size_t i = segment_at(s_m);
  const Eigen::Vector2d d = points_[i + 1] - points_[i];
  return std::atan2(d.y(), d.x());
}

double ReferencePath::width_at(double s_m) const { return widths_[segment_at(s_m)]; }

PathProjection ReferencePath::project(const Eigen::Vector2d& p) const {
  return project(p, -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
}

PathProjection ReferencePath::project(const Eigen::Vector2d& p, double s_min_m, double s_max_m) const {
  AC_CHECK(!empty());
  PathProjection best;
  double best_dist = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < points_.size(); ++i) {
    if (s_[i + 1] < s_min_m || s_[i] > s_max_m) continue;
    const Eigen::Vector2d a = points_[i], ab = points_[i + 1] - a;
    const double len = s_[i + 1] - s_[i];
    const double t = std::clamp((p - a).dot(ab) / (len * len), 0.0, 1.0);
    const Eigen::Vector2d q = a + t * ab;
    const double dist = (p - q).norm();
    if (dist < best_dist - 1e-12) {
      best_dist = dist;
      const Eigen::Vector2d f = ab / len;
      const Eigen::Vector2d r = p - a;
      best = PathProjection{s_[i] + t * len, f.x() * r.y() - f.y() * r.x(), std::atan2(f.y(), f.x()), i};
    }
  }
  if (!std::isfinite(best_dist)) return project(p);  // window outside the path: fall back to all segments
  return best;
}

}  // namespace autocast::planner
