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

namespace {

// A lane's centre line as (points, arc length at each point).
struct Line {
  std::vector<Eigen::Vector2d> p;
  std::vector<double> s;
  explicit Line(const Lane& lane) {
    for (const auto& q : lane.shape) {
      const Eigen::Vector2d v = xy(q);
      if (!p.empty() && (v - p.back()).norm() < 1e-6) continue;
      s.push_back(p.empty() ? 0.0 : s.back() + (v - p.back()).norm());
      p.push_back(v);
    }
  }
  double length() const { return s.empty() ? 0.0 : s.back(); }
  Eigen::Vector2d at(double u) const {
    const auto it = std::upper_bound(s.begin(), s.end(), u);
    const std::size_t j = std::clamp<std::size_t>(static_cast<std::size_t>(it - s.begin()), 1, p.size() - 1);
    const double span = s[j] - s[j - 1];
    const double t = span > 0 ? std::clamp((u - s[j - 1]) / span, 0.0, 1.0) : 1.0;
    return p[j - 1] + t * (p[j] - p[j - 1]);
  }
};

}  // namespace

Expected<ReferencePath> ReferencePath::from_lanes(const RoadNetwork& net, const std::vector<std::string>& lane_ids,
                                                  double lane_change_m) {
  if (lane_ids.empty()) return Error{"planner route: empty lane list, expected at least one lane id"};
  std::vector<Eigen::Vector2d> pts;
  std::vector<double> widths;
  std::vector<LaneChange> changes;
  double s_end = 0.0;  // arc length of pts
  auto add = [&](const Eigen::Vector2d& q, double width_m) {
    if (!pts.empty()) {
      if ((q - pts.back()).norm() < 1e-6) return;
      widths.push_back(width_m);
      s_end += (q - pts.back()).norm();
    }
    pts.push_back(q);
  };
  auto append = [&](const Lane& lane) {
    for (const auto& p : lane.shape) add(xy(p), lane.width_m);
  };
  const Lane* prev = nullptr;
  for (std::size_t k = 0; k < lane_ids.size(); ++k) {
    const std::string& id = lane_ids[k];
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
    const Lane* next = k + 1 < lane_ids.size() ? net.find_lane(lane_ids[k + 1]) : nullptr;
    if (next != nullptr && !lane->internal && !next->internal && next->edge == lane->edge) {
      if (k + 2 < lane_ids.size())
        if (const Lane* third = net.find_lane(lane_ids[k + 2]); third && !third->internal && third->edge == lane->edge)
          return Error{"planner route: lanes '" + id + "', '" + next->id + "', '" + third->id + "' in a row are all on edge '" +
                       lane->edge + "', expected at most one lane change per edge"};
      if (next->shape.size() < 2) return Error{"planner route: lane '" + next->id + "' has fewer than two shape points"};
      // Lanes of one edge are offsets of the edge's shape: points at the same share of their lengths
      // face each other. Blend from `lane` to `next` over the first lane_change_m of the edge.
      const Line from(*lane), to(*next);
      const double len = from.length(), ratio = len > 0 ? to.length() / len : 1.0;
      const double span = std::clamp(lane_change_m, 1.0, std::max(1.0, len));
      const Eigen::Vector2d dir = (from.at(std::min(1.0, len)) - from.p.front()).normalized();
      const Eigen::Vector2d gap = to.p.front() - from.p.front();
      const double start = pts.empty() ? 0.0 : s_end + (from.p.front() - pts.back()).norm();
      const int n = std::max(2, static_cast<int>(std::ceil(span)));  // a point a metre
      const double w = std::max(lane->width_m, next->width_m);
      for (int i = 0; i <= n; ++i) {
        const double u = span * i / n, t = u / span, blend = t * t * (3 - 2 * t);
        add((1 - blend) * from.at(u) + blend * to.at(u * ratio), w);
      }
      for (std::size_t j = 0; j < to.p.size(); ++j)
        if (to.s[j] > span * ratio + 1e-6) add(to.p[j], next->width_m);
      changes.push_back(LaneChange{start, start + span, dir.x() * gap.y() - dir.y() * gap.x(), start + len, from.p,
                                   lane->width_m});
      prev = next;
      ++k;
      continue;
    }
    append(*lane);
    prev = lane;
  }
  if (pts.size() < 2) return Error{"planner route: lanes give fewer than two distinct points"};
  ReferencePath ref(std::move(pts), std::move(widths));
  ref.changes_ = std::move(changes);
  return ref;
}

ReferencePath ReferencePath::keeping_lane(std::size_t k) const {
  AC_CHECK_LT(k, changes_.size());
  const LaneChange& c = changes_[k];
  std::vector<Eigen::Vector2d> pts;
  std::vector<double> widths;
  for (std::size_t i = 0; i < points_.size() && s_[i] < c.start_s_m - 1e-6; ++i) {
    if (!pts.empty()) widths.push_back(widths_[i - 1]);
    pts.push_back(points_[i]);
  }
  for (const auto& q : c.old_lane) {
    if (!pts.empty()) widths.push_back(c.old_width_m);
    pts.push_back(q);
  }
  // Lane changes before k are part of the way there; k and later ones are not taken.
  ReferencePath out(std::move(pts), std::move(widths));
  out.changes_.assign(changes_.begin(), changes_.begin() + static_cast<std::ptrdiff_t>(k));
  return out;
}

bool ReferencePath::changes_lane_within(double s0_m, double s1_m) const {
  return std::any_of(changes_.begin(), changes_.end(), [&](const LaneChange& c) { return c.end_s_m >= s0_m && c.start_s_m <= s1_m; });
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
