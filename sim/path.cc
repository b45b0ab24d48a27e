#include "sim/path.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/core/check.h"

namespace autocast::sim {

Path::Path(std::vector<Eigen::Vector2d> points) {
  for (const auto& q : points)
    if (p_.empty() || (q - p_.back()).norm() > 1e-6) p_.push_back(q);
  s_.resize(p_.size(), 0.0);
  for (std::size_t i = 1; i < p_.size(); ++i) s_[i] = s_[i - 1] + (p_[i] - p_[i - 1]).norm();
}

std::size_t Path::segment_at(double s_m) const {
  AC_CHECK_GE(p_.size(), 2u);
  auto it = std::upper_bound(s_.begin(), s_.end(), s_m);
  std::size_t i = it == s_.begin() ? 0 : static_cast<std::size_t>(it - s_.begin()) - 1;
  return std::min(i, p_.size() - 2);
}

Eigen::Vector2d Path::point_at(double s_m) const {
  s_m = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = segment_at(s_m);
  const double len = s_[i + 1] - s_[i];
  const double u = len > 0 ? (s_m - s_[i]) / len : 0.0;
  return p_[i] + u * (p_[i + 1] - p_[i]);
}

double Path::heading_at(double s_m) const {
  const std::size_t i = segment_at(std::clamp(s_m, 0.0, length_m()));
  const Eigen::Vector2d d = p_[i + 1] - p_[i];
  return std::atan2(d.y(), d.x());
}

double Path::project(const Eigen::Vector2d& q) const {
  double best = std::numeric_limits<double>::infinity(), best_s = 0.0;
  for (std::size_t i = 0; i + 1 < p_.size(); ++i) {
    const Eigen::Vector2d ab = p_[i + 1] - p_[i];
    const double t = std::clamp((q - p_[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const double d = (p_[i] + t * ab - q).norm();
    if (d < best) { best = d; best_s = s_[i] + t * ab.norm(); }
  }
  return best_s;
}

bool Path::first_crossing(const Path& other, double& s_this, double& s_other) const {
  auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); };
  for (std::size_t i = 0; i + 1 < p_.size(); ++i) {
    const Eigen::Vector2d r = p_[i + 1] - p_[i];
    for (std::size_t j = 0; j + 1 < other.p_.size(); ++j) {
      const Eigen::Vector2d q = other.p_[j + 1] - other.p_[j];
      const double den = cross(r, q);
      if (std::abs(den) < 1e-12) continue;  // parallel segments never count as a crossing
      const Eigen::Vector2d w = other.p_[j] - p_[i];
      const double t = cross(w, q) / den, u = cross(w, r) / den;
      if (t >= 0 && t <= 1 && u >= 0 && u <= 1) {
        s_this = s_[i] + t * r.norm();
        s_other = other.s_[j] + u * q.norm();
        return true;
      }
    }
  }
  return false;
}

Expected<Path> lane_chain_path(const RoadNetwork& net, const std::vector<std::string>& lanes) {
  std::vector<Eigen::Vector2d> pts;
  auto append = [&](const Lane& l) {
    for (const auto& q : l.shape) pts.emplace_back(q.x(), q.y());
  };
  for (std::size_t k = 0; k < lanes.size(); ++k) {
    const Lane* lane = net.find_lane(lanes[k]);
    if (!lane) return Error{"lane '" + lanes[k] + "' is not in the network"};
    if (k + 1 == lanes.size()) {
      append(*lane);
      break;
    }
    // Two lanes of one edge in a row: a lane change on it. The path runs along the second (progress
    // along the edge is the same on either).
    if (const Lane* next = net.find_lane(lanes[k + 1]); next && !lane->internal && next->edge == lane->edge) continue;
    append(*lane);
    const LaneLink* link = nullptr;
    for (const auto& l : lane->links)
      if (l.to_lane == lanes[k + 1]) link = &l;
    if (!link) return Error{"lane '" + lanes[k] + "' has no connection to lane '" + lanes[k + 1] + "'"};
    // Walk the chain of internal lanes (a left turn can pass an internal junction: two of them).
    std::string via = link->via_lane;
    for (int guard = 0; !via.empty() && via != lanes[k + 1] && guard < 8; ++guard) {
      const Lane* internal = net.find_lane(via);
      if (!internal) break;
      append(*internal);
      via = internal->links.empty() ? "" : internal->links.front().via_lane.empty() ? internal->links.front().to_lane
                                                                                    : internal->links.front().via_lane;
    }
  }
  Path path(std::move(pts));
  if (path.points().size() < 2) return Error{"lanes give a path shorter than one segment"};
  return path;
}

double PassManoeuvre::offset_at(double s) const {
  auto ramp = [&](double u) { return offset_m * 0.5 * (1.0 - std::cos(kPi * std::clamp(u, 0.0, 1.0))); };
  if (s <= s_start_m || s >= s_end_m) return 0.0;
  if (s < s_start_m + ramp_m) return ramp((s - s_start_m) / ramp_m);
  if (s > s_end_m - ramp_m) return ramp((s_end_m - s) / ramp_m);
  return offset_m;
}

Path shifted_path(const Path& base, const PassManoeuvre& m, double step_m) {
  std::vector<Eigen::Vector2d> pts;
  const double len = base.length_m();
  for (double s = 0.0;; s += step_m) {
    const double ss = std::min(s, len);
    const double h = base.heading_at(ss);
    const Eigen::Vector2d left(-std::sin(h), std::cos(h));
    pts.push_back(base.point_at(ss) + m.offset_at(ss) * left);
    if (ss >= len) break;
  }
  return Path(std::move(pts));
}

}  // namespace autocast::sim
