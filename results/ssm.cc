#include "results/ssm.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

namespace autocast::results {
namespace {

// Headings at least this far from parallel and from opposite cross (SSAM, FHWA-HRT-08-051, classes a
// conflict under 30 degrees as rear-end; cars passing in their own lanes are the opposite case).
constexpr double kAcrossDeg = 30.0;

std::uint64_t cell_key(std::int64_t ix, std::int64_t iy) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) << 32) | static_cast<std::uint32_t>(iy);
}

// Calls f(key) for every raster cell whose centre lies inside the box.
template <typename F>
void for_cells(const OrientedBox2& box, F&& f) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& c : box.corners()) {
    x0 = std::min(x0, c.x());
    x1 = std::max(x1, c.x());
    y0 = std::min(y0, c.y());
    y1 = std::max(y1, c.y());
  }
  const auto lo = [](double v) { return static_cast<std::int64_t>(std::floor(v / kConflictCellM)); };
  for (std::int64_t ix = lo(x0); ix <= lo(x1); ++ix) {
    for (std::int64_t iy = lo(y0); iy <= lo(y1); ++iy) {
      const Eigen::Vector2d centre((static_cast<double>(ix) + 0.5) * kConflictCellM,
                                   (static_cast<double>(iy) + 0.5) * kConflictCellM);
      if (box.contains(centre)) f(cell_key(ix, iy));
    }
  }
}

// Where the projections of a box onto the unit axis n lie.
std::pair<double, double> project(const OrientedBox2& b, const Eigen::Vector2d& n) {
  double lo = 1e300, hi = -1e300;
  for (const auto& c : b.corners()) {
    const double p = c.dot(n);
    lo = std::min(lo, p);
    hi = std::max(hi, p);
  }
  return {lo, hi};
}

}  // namespace

// Separating axes under linear relative motion: on each of the four box axes the projections
// overlap during one time interval (or always / never); the boxes touch where all four overlap.
double time_to_collision(const MovingBox& a, const MovingBox& b, double horizon_s) {
  const Eigen::Vector2d w = b.velocity - a.velocity;  // b's motion as a sees it
  double enter = 0.0;
  double leave = horizon_s;
  for (double h : {a.box.heading_rad, b.box.heading_rad}) {
    for (const Eigen::Vector2d& n : {Eigen::Vector2d(std::cos(h), std::sin(h)), Eigen::Vector2d(-std::sin(h), std::cos(h))}) {
      const auto [a0, a1] = project(a.box, n);
      const auto [b0, b1] = project(b.box, n);
      const double s = w.dot(n);
      if (std::abs(s) < 1e-12) {
        if (b1 < a0 || a1 < b0) return SsmSummary::kInf;  // separated on this axis for ever
        continue;
      }
      double t0 = (a0 - b1) / s;
      double t1 = (a1 - b0) / s;
      if (t0 > t1) std::swap(t0, t1);
      enter = std::max(enter, t0);
      leave = std::min(leave, t1);
      if (enter > leave) return SsmSummary::kInf;
    }
  }
  return enter;
}

void SsmSummary::merge(const SsmSummary& o) {
  min_ttc_s = std::min(min_ttc_s, o.min_ttc_s);
  max_drac_mps2 = std::max(max_drac_mps2, o.max_drac_mps2);
  pet_s = std::min(pet_s, o.pet_s);
  closest_in_conflict_m = std::min(closest_in_conflict_m, o.closest_in_conflict_m);
  conflict_area = conflict_area || o.conflict_area;
}

void SsmTracker::mark(Raster& raster, const OrientedBox2& box, double t_s) {
  for_cells(box, [&](std::uint64_t k) {
    auto [it, fresh] = raster.try_emplace(k, Occupancy{t_s, t_s, box.heading_rad});
    if (!fresh) it->second.last_s = t_s;
  });
}

MovingBox moving_box(const VehicleState& v) { return {v.box(), v.speed_mps * v.pose.forward()}; }

void SsmTracker::observe_ego(double t_s, const MovingBox& ego) {
  if (t_s <= ego_last_t_) return;
  mark(ego_cells_, ego.box, t_s);
  ego_last_t_ = t_s;
}

void SsmTracker::observe(double t_s, const MovingBox& ego, int other, const MovingBox& other_box) {
  observe_ego(t_s, ego);
  Pair& p = pairs_[other];
  mark(p.other_cells, other_box.box, t_s);
  p.samples.push_back({t_s, ego.box, other_box.box});
  const double ttc = time_to_collision(ego, other_box);
  if (ttc < p.min_ttc_s) p.min_ttc_s = ttc;
  if (std::isfinite(ttc) && ttc > 0) {
    const double closing = (other_box.velocity - ego.velocity).norm();
    p.max_drac_mps2 = std::max(p.max_drac_mps2, closing / (2 * ttc));
  }
}

SsmSummary SsmTracker::pair_summary(int other) const {
  SsmSummary s;
  const auto it = pairs_.find(other);
  if (it == pairs_.end()) return s;
  const Pair& p = it->second;
  s.min_ttc_s = p.min_ttc_s;
  s.max_drac_mps2 = p.max_drac_mps2;
  // Conflict area: cells both swept. PET per cell = gap between the occupancies (0 if they overlap).
  std::unordered_set<std::uint64_t> conflict;
  for (const auto& [k, oc] : p.other_cells) {
    const auto e = ego_cells_.find(k);
    if (e == ego_cells_.end()) continue;
    const Occupancy& eo = e->second;
    if (min_crossing_rad_ > 0 && std::abs(wrap_angle(eo.heading_rad - oc.heading_rad)) < min_crossing_rad_) continue;
    conflict.insert(k);
    const double gap = std::max(eo.first_s, oc.first_s) - std::min(eo.last_s, oc.last_s);
    s.pet_s = std::min(s.pet_s, std::max(0.0, gap));
  }
  s.conflict_area = !conflict.empty();
  if (!s.conflict_area) return s;
  for (const Sample& smp : p.samples) {
    const double d = box_distance(smp.ego, smp.other);
    if (d >= s.closest_in_conflict_m) continue;
    bool ego_in = false, other_in = false;
    for_cells(smp.ego, [&](std::uint64_t k) { ego_in = ego_in || conflict.count(k) > 0; });
    for_cells(smp.other, [&](std::uint64_t k) { other_in = other_in || conflict.count(k) > 0; });
    if ((ego_in && other_in) || ((ego_in || other_in) && headings_across(smp.ego.heading_rad, smp.other.heading_rad, kAcrossDeg))) s.closest_in_conflict_m = d;
  }
  return s;
}

SsmSummary SsmTracker::summary() const {
  SsmSummary s;
  for (const auto& [other, pair] : pairs_) s.merge(pair_summary(other));
  return s;
}

}  // namespace autocast::results
