#include "perception/spatial.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "perception/objects.h"
#include "sim/core/check.h"

namespace autocast::perception {

namespace {

// The part [s0, s1] of segment p + s (q - p), s in [0, 1], inside box b (slab test in the box frame,
// Kay & Kajiya); false when the segment misses b.
bool segment_box_interval(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const OrientedBox2& b, double& s0,
                          double& s1) {
  const Eigen::Vector2d f(std::cos(b.heading_rad), std::sin(b.heading_rad)), l(-f.y(), f.x());
  const Eigen::Vector2d o = p - b.center, d = q - p;
  const double org[2] = {o.dot(f), o.dot(l)}, dir[2] = {d.dot(f), d.dot(l)};
  const double half[2] = {b.length_m / 2, b.width_m / 2};
  s0 = 0.0;
  s1 = 1.0;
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

}  // namespace

bool segment_hits_box(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const OrientedBox2& b) {
  double s0, s1;
  return segment_box_interval(p, q, b, s0, s1);
}

namespace {

// A size class's roof: a car's is 1.5 m; trucks and buses are 3-4 m tall, 3.5 m taken. An object is tall
// when its footprint exceeds a car's or its points span more height than a car has (a car's body spans
// ~1.4 m from sill to roof; a truck seen only in part still shows >= 2 m of its side).
constexpr double kCarTopM = 1.5, kTallTopM = 3.5, kTallSpanM = 2.0;

KnownBox completed(const OrientedBox2& box, std::span<const Eigen::Vector3f> points, double z_bottom_m, double z_top_m,
                   const Eigen::Vector2d& observer, double min_width_m) {
  const bool tall = box.length_m >= 6.5 || box.width_m >= 2.3 || z_top_m - z_bottom_m >= kTallSpanM;
  return KnownBox{complete_box(box, points, observer, min_width_m), z_top_m, tall ? kTallTopM : kCarTopM};
}

}  // namespace

KnownBox known_box(const DetectedObject& o, const Eigen::Vector2d& observer, double min_width_m) {
  return completed(o.box, o.points_world, o.z_min_m, o.z_max_m, observer, min_width_m);
}

KnownBox known_box(const Track& t, const Eigen::Vector2d& observer, double min_width_m) {
  if (t.points_world.empty()) return completed(t.box, {}, 0.0, kCarTopM, observer, min_width_m);
  double z_top = -std::numeric_limits<double>::infinity(), z_bottom = std::numeric_limits<double>::infinity();
  for (const auto& p : t.points_world) z_top = std::max<double>(z_top, p.z()), z_bottom = std::min<double>(z_bottom, p.z());
  return completed(t.box, t.points_world, z_bottom, z_top, observer, min_width_m);
}

std::vector<KnownBox> known_boxes(std::span<const Track> tracks, const VehicleState& self, const Eigen::Vector2d& sensor_xy) {
  std::vector<KnownBox> out;
  out.reserve(tracks.size() + 1);
  for (const auto& t : tracks) out.push_back(known_box(t, sensor_xy));
  out.push_back(KnownBox{self.box(), self.z_m + self.height_m});
  return out;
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

// The part [s0, s1] of segment p-q inside the polygon: from its first to its last crossing of the
// boundary (q inside: to q). False when the segment stays outside.
bool segment_polygon_interval(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const std::vector<Eigen::Vector2d>& poly,
                              double& s0, double& s1) {
  s0 = 2.0;
  s1 = -1.0;
  const Eigen::Vector2d d = q - p;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - a;
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d w = a - p;
    const double s = (w.x() * e.y() - w.y() * e.x()) / den, u = (w.x() * d.y() - w.y() * d.x()) / den;
    if (s < 0 || s > 1 || u < 0 || u > 1) continue;
    s0 = std::min(s0, s);
    s1 = std::max(s1, s);
  }
  if (point_in_polygon(q, poly)) {
    s0 = std::min(s0, 1.0);
    s1 = 1.0;
  }
  return s0 <= s1;
}

// With heights, the sight line from j's sensor to an aim at z_aim, crossing an occluder's footprint
// over [s0, s1], is blocked only when its lowest point there is below the occluder's top.
bool below_top(const ViewerSensor& j, double z_aim, double s0, double s1, double z_top, bool heights) {
  if (!heights) return true;
  const double z0 = j.z_m + (z_aim - j.z_m) * s0, z1 = j.z_m + (z_aim - j.z_m) * s1;
  return std::min(z0, z1) < z_top;
}

// The angular interval box b subtends at p, relative to direction `axis` (radians, in (-pi, pi]).
std::pair<double, double> angular_interval(const OrientedBox2& b, const Eigen::Vector2d& p, const Eigen::Vector2d& axis) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& c : b.corners()) {
    const Eigen::Vector2d v = c - p;
    const double a = std::atan2(axis.x() * v.y() - axis.y() * v.x(), axis.dot(v));
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  return {lo, hi};
}

}  // namespace

bool visible(std::span<const KnownBox> known, std::size_t k, const ViewerSensor& j, const VisibilityConfig& config,
             std::span<const MapOccluder> map_occluders) {
  AC_CHECK_LT(k, known.size());
  const KnownBox& target = known[k];
  const double target_top = std::max(target.z_top_m, target.class_top_m);
  const Eigen::Vector2d& p = j.position;
  if (nearest_distance(target.box, p) > j.range_m) return false;
  // Occluders that can matter: not k, not j itself, no farther than k's far side, and overlapping the
  // angles k subtends (an occluder across the +-pi seam of the interval keeps a wide interval: kept).
  const double far = farthest_distance(target.box, p);
  Eigen::Vector2d axis = target.box.center - p;
  if (axis.norm() < 1e-9) axis = {1, 0};
  const Eigen::Vector2d unit_axis = axis.normalized();
  const auto [t_lo, t_hi] = angular_interval(target.box, p, unit_axis);
  std::vector<const KnownBox*> boxes;
  for (std::size_t o = 0; o < known.size(); ++o) {
    if (o == k) continue;
    const OrientedBox2& b = known[o].box;
    // b lies within its circumradius of its centre: a box whose circle is wholly beyond k's far side,
    // or wholly outside the angles k subtends, is dropped below anyway; these bounds skip the exact
    // distance and angles (a sincos and four atan2) for it. 1e-9 for the corners' rounding.
    const Eigen::Vector2d to_b = b.center - p;
    const double d = to_b.norm(), r = 0.5 * std::hypot(b.length_m, b.width_m) + 1e-9;
    if (d - r > far) continue;
    if (d > r) {
      const double bearing = std::atan2(unit_axis.x() * to_b.y() - unit_axis.y() * to_b.x(), unit_axis.dot(to_b)), half = std::asin(r / d);
      const bool wraps = bearing - half <= -kPi + 1e-6 || bearing + half >= kPi - 1e-6;  // the exact interval may wrap
      if (!wraps && (bearing + half < t_lo - 1e-9 || bearing - half > t_hi + 1e-9)) continue;
    }
    const double near = nearest_distance(b, p);
    if (near <= config.viewer_body_m || near > far) continue;  // near == 0: b contains p
    if (config.same_vehicle_gap_m > 0 && boxes_nearer_than(b, target.box, config.same_vehicle_gap_m)) continue;
    const auto [lo, hi] = angular_interval(b, p, unit_axis);
    if (hi < t_lo || lo > t_hi) continue;
    boxes.push_back(&known[o]);
  }
  if (boxes.empty() && map_occluders.empty()) return true;

  std::vector<Eigen::Vector2d> aims;
  const auto corners = target.box.corners();
  for (int e = 0; e < 4; ++e) {
    const Eigen::Vector2d a = corners[e], b = corners[(e + 1) % 4];
    const int n = config.combine_occluders ? std::max(1, static_cast<int>(std::ceil((b - a).norm() / config.aim_spacing_m))) : 1;
    for (int s = 0; s < n; ++s) aims.push_back(a + (b - a) * (static_cast<double>(s) / n));
  }
  auto box_blocks = [&](const KnownBox& occ, const Eigen::Vector2d& aim) {
    double s0, s1;
    return segment_box_interval(p, aim, occ.box, s0, s1) && below_top(j, target_top, s0, s1, occ.z_top_m, config.use_heights);
  };
  auto map_blocks = [&](const MapOccluder& occ, const Eigen::Vector2d& aim) {
    double s0, s1;
    return occ.footprint.size() >= 3 && !point_in_polygon(p, occ.footprint) &&
           segment_polygon_interval(p, aim, occ.footprint, s0, s1) &&
           below_top(j, target_top, s0, s1, occ.z_top_m, config.use_heights);
  };
  if (!config.combine_occluders) {  // the chapter: one occluder whose shadow holds all of k
    for (const KnownBox* occ : boxes)
      if (std::all_of(aims.begin(), aims.end(), [&](const auto& aim) { return box_blocks(*occ, aim); })) return false;
    for (const auto& occ : map_occluders)
      if (std::all_of(aims.begin(), aims.end(), [&](const auto& aim) { return map_blocks(occ, aim); })) return false;
    return true;
  }
  for (const auto& aim : aims) {
    bool blocked = false;
    for (std::size_t o = 0; o < boxes.size() && !blocked; ++o) blocked = box_blocks(*boxes[o], aim);
    for (std::size_t o = 0; o < map_occluders.size() && !blocked; ++o) blocked = map_blocks(map_occluders[o], aim);
    if (!blocked) return true;
  }
  return false;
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

namespace {

// OrientedBox2::corners() of (center, length, width) with its heading's (cos, sin) given: the same
// arithmetic, so the same corners.
std::array<Eigen::Vector2d, 4> corners_of(const Eigen::Vector2d& center, double length_m, double width_m,
                                          const Eigen::Vector2d& f) {
  const Eigen::Vector2d l(-f.y(), f.x());
  const Eigen::Vector2d hf = f * (length_m / 2), hl = l * (width_m / 2);
  return {center + hf + hl, center - hf + hl, center - hf - hl, center + hf - hl};
}

// One axis of the separating-axis test of boxes_intersect (touching counts as intersecting).
bool separated_on(const std::array<Eigen::Vector2d, 4>& ca, const std::array<Eigen::Vector2d, 4>& cb,
                  const Eigen::Vector2d& axis) {
  double alo = std::numeric_limits<double>::infinity(), ahi = -alo, blo = alo, bhi = -alo;
  for (const auto& p : ca) {
    const double t = p.dot(axis);
    alo = std::min(alo, t);
    ahi = std::max(ahi, t);
  }
  for (const auto& p : cb) {
    const double t = p.dot(axis);
    blo = std::min(blo, t);
    bhi = std::max(bhi, t);
  }
  return ahi < blo || bhi < alo;
}

bool sat_intersect(const std::array<Eigen::Vector2d, 4>& ca, const Eigen::Vector2d& fa,
                   const std::array<Eigen::Vector2d, 4>& cb, const Eigen::Vector2d& fb) {
  for (const Eigen::Vector2d& f : {fa, fb})
    for (const Eigen::Vector2d& axis : {f, Eigen::Vector2d(-f.y(), f.x())})
      if (separated_on(ca, cb, axis)) return false;
  return true;
}

int relevance_steps(const RelevanceConfig& c) { return static_cast<int>(std::ceil(c.horizon_s / c.step_s)); }

}  // namespace

RelevanceProbe::Target::Target(const Track& k, const RelevanceConfig& c) : box(k.box), velocity(k.velocity_mps) {
  speed = velocity.norm();
  sweeps = c.time_slack_s > 0 && speed >= 1e-6;
  if (sweeps) {
    u = velocity / speed;
    n = Eigen::Vector2d(-u.y(), u.x());
    lo_u = 1e300, hi_u = -1e300, lo_n = 1e300, hi_n = -1e300;
    for (const auto& corner : box.corners()) {
      const Eigen::Vector2d r = corner - box.center;
      lo_u = std::min(lo_u, r.dot(u)), hi_u = std::max(hi_u, r.dot(u));
      lo_n = std::min(lo_n, r.dot(n)), hi_n = std::max(hi_n, r.dot(n));
    }
    const double h = std::atan2(u.y(), u.x());
    f = Eigen::Vector2d(std::cos(h), std::sin(h));
    // The swept box grows along u by ahead - back <= 2 speed slack (relevance() below).
    reach = 0.5 * std::hypot(hi_u - lo_u + 2 * speed * c.time_slack_s, hi_n - lo_n) + 1e-6;
  } else {
    f = Eigen::Vector2d(std::cos(box.heading_rad), std::sin(box.heading_rad));
    reach = 0.5 * std::hypot(box.length_m, box.width_m) + 1e-6;
  }
  // Every swept box lies within 1.5 half-diagonals (more than sqrt 2) of the centre's path from now to
  // the last step plus the slack; 1 mm more for rounding.
  const double reach_s = relevance_steps(c) * c.step_s + (sweeps ? c.time_slack_s : 0.0);
  const double r = 0.75 * std::hypot(box.length_m, box.width_m) + 1e-3;
  const Eigen::Vector2d end = box.center + velocity * reach_s;
  lo = box.center.cwiseMin(end).array() - r;
  hi = box.center.cwiseMax(end).array() + r;
}

RelevanceProbe::RelevanceProbe(const Trajectory& tj, double j_length_m, double j_width_m, Time now, const RelevanceConfig& c)
    : trajectory_(&tj), length_m_(j_length_m), width_m_(j_width_m), now_(now), config_(c) {
  // Every pose of the trajectory lies in its waypoints' bounding box (it interpolates between them and
  // holds the ends), and every corner of j's box within half its diagonal of the pose; 1 mm for rounding.
  coarse_lo_ = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  coarse_hi_ = -coarse_lo_;
  for (const auto& w : tj.waypoints) {
    coarse_lo_ = coarse_lo_.cwiseMin(w.pose.position());
    coarse_hi_ = coarse_hi_.cwiseMax(w.pose.position());
  }
  const double reach = 0.5 * std::hypot(j_length_m + 2 * c.margin_m, j_width_m + 2 * c.margin_m) + 1e-3;
  reach_ = reach;
  coarse_lo_.array() -= reach;
  coarse_hi_.array() += reach;
}

void RelevanceProbe::make_steps() {
  made_ = true;
  const Trajectory& tj = *trajectory_;
  const RelevanceConfig& c = config_;
  if (tj.empty()) return;
  const int steps = relevance_steps(c);
  steps_.reserve(static_cast<std::size_t>(steps) + 1);
  lo_ = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  hi_ = -lo_;
  for (int s = 0; s <= steps; ++s) {
    const double dt = s * c.step_s;
    const Pose2 pj = tj.at(now_ + Time::from_seconds(dt));
    const OrientedBox2 bj{pj.position(), length_m_ + 2 * c.margin_m, width_m_ + 2 * c.margin_m, pj.heading_rad};
    const Eigen::Vector2d f(std::cos(bj.heading_rad), std::sin(bj.heading_rad));  // once: corners() would redo it
    Step st{corners_of(bj.center, bj.length_m, bj.width_m, f), f, bj.center};
    if (!steps_.empty()) max_step_m_ = std::max(max_step_m_, (st.centre - steps_.back().centre).norm());
    if (steps_.size() % kChunkSteps == 0) chunk_bounds_.emplace_back(Eigen::Vector2d::Constant(1e300), Eigen::Vector2d::Constant(-1e300));
    auto& [chunk_lo, chunk_hi] = chunk_bounds_.back();
    for (const auto& p : st.corners) {
      lo_ = lo_.cwiseMin(p), hi_ = hi_.cwiseMax(p);
      chunk_lo = chunk_lo.cwiseMin(p), chunk_hi = chunk_hi.cwiseMax(p);
    }
    steps_.push_back(st);
  }
}

void RelevanceProbe::prepare() {
  if (!made_) make_steps();
}

Relevance RelevanceProbe::relevance(const Target& k) {
  if (trajectory_->empty()) return {};
  if (k.hi.x() < coarse_lo_.x() || k.lo.x() > coarse_hi_.x() || k.hi.y() < coarse_lo_.y() || k.lo.y() > coarse_hi_.y()) return {};
  prepare();
  return std::as_const(*this).relevance(k);
}

Relevance RelevanceProbe::relevance(const Target& k) const {
  AC_CHECK(made_);
  Relevance r;
  if (trajectory_->empty()) return r;
  if (k.hi.x() < lo_.x() || k.lo.x() > hi_.x() || k.hi.y() < lo_.y() || k.lo.y() > hi_.y()) return r;  // never near
  const RelevanceConfig& c = config_;
  // Boxes whose circumscribed circles are apart cannot meet, and the gap between the circles closes
  // by at most `closing` per step (k moves at most speed * step_s, j at most its largest step): a
  // gap g rules out the next ceil(g / closing) - 1 steps too.
  const double apart = k.reach + reach_;
  const double closing = (k.speed * c.step_s + max_step_m_) * (1 + 1e-9) + 1e-9;
  // k's (swept) box at step s: its centre, and its length along k.f (swept_box(k, dt, slack), term by term).
  auto k_at = [&](std::size_t s, double& length) {
    const double dt = static_cast<int>(s) * c.step_s;
    if (k.sweeps) {
      const double back = k.speed * std::max(0.0, dt - c.time_slack_s), ahead = k.speed * (dt + c.time_slack_s);
      const double lo_u = k.lo_u + back, hi_u = k.hi_u + ahead;
      length = hi_u - lo_u;
      return Eigen::Vector2d(k.box.center + k.u * (lo_u + hi_u) / 2 + k.n * (k.lo_n + k.hi_n) / 2);
    }
    length = k.box.length_m;
    Eigen::Vector2d centre = k.box.center;
    centre += k.velocity * dt;
    return centre;
  };
  const double k_width = k.sweeps ? k.hi_n - k.lo_n : k.box.width_m;
  const double j_half_length = (length_m_ + 2 * c.margin_m) / 2, j_half_width = (width_m_ + 2 * c.margin_m) / 2;
  std::size_t checked_chunk = steps_.size();
  for (std::size_t s = 0; s < steps_.size(); ++s) {
    // A chunk of steps whose bounds k's boxes miss is skipped whole. k's centre moves along a segment
    // over a chunk (linear motion; a sweep's centre only advances along u), so the bound of its ends,
    // widened by k's circumradius, holds every box of k in the chunk.
    if (const std::size_t chunk = s / kChunkSteps; chunk != checked_chunk) {
      checked_chunk = chunk;
      const std::size_t last = std::min(steps_.size(), (chunk + 1) * kChunkSteps) - 1;
      double unused;
      const Eigen::Vector2d a = k_at(s, unused), b = k_at(last, unused);
      const Eigen::Vector2d lo = a.cwiseMin(b).array() - k.reach, hi = a.cwiseMax(b).array() + k.reach;
      const auto& [jlo, jhi] = chunk_bounds_[chunk];
      if (hi.x() < jlo.x() || lo.x() > jhi.x() || hi.y() < jlo.y() || lo.y() > jhi.y()) {
        s = last;
        continue;
      }
    }
    double length;
    const Eigen::Vector2d centre = k_at(s, length);
    const double d2 = (centre - steps_[s].centre).squaredNorm();  // the circle test above
    if (d2 > apart * apart) {
      const double steps_clear = std::ceil((std::sqrt(d2) - apart) / closing) - 1;
      if (steps_clear > 0) s += static_cast<std::size_t>(std::min(steps_clear, static_cast<double>(steps_.size())));
      continue;
    }
    // The separating axes from the boxes' half extents (no corners): an axis that separates them by
    // more than rounding decides at once; the corner test below has the last word otherwise.
    {
      const Eigen::Vector2d& fj = steps_[s].f;
      const Eigen::Vector2d d = centre - steps_[s].centre, lj(-fj.y(), fj.x()), lk(-k.f.y(), k.f.x());
      const double cs = std::abs(fj.dot(k.f)), sn = std::abs(fj.x() * k.f.y() - fj.y() * k.f.x());
      const double hk_l = length / 2, hk_w = k_width / 2;
      constexpr double kRound = 1e-9;
      if (std::abs(d.dot(fj)) > j_half_length + hk_l * cs + hk_w * sn + kRound ||
          std::abs(d.dot(lj)) > j_half_width + hk_l * sn + hk_w * cs + kRound ||
          std::abs(d.dot(k.f)) > hk_l + j_half_length * cs + j_half_width * sn + kRound ||
          std::abs(d.dot(lk)) > hk_w + j_half_length * sn + j_half_width * cs + kRound)
        continue;
    }
    const double dt = static_cast<int>(s) * c.step_s;
    const std::array<Eigen::Vector2d, 4> ck = corners_of(centre, length, k_width, k.f);
    if (sat_intersect(steps_[s].corners, steps_[s].f, ck, k.f)) {
      r.can_collide = true;
      r.ttc_s = dt;
      r.inverse_ttc_ms = std::min(1.0, 1.0 / std::max(dt * 1000.0, 1e-300));
      return r;
    }
  }
  return r;
}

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
