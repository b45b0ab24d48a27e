#include "results/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/core/check.h"
#include "sim/core/geometry.h"

namespace autocast::results {
namespace {

bool is_actor(Role r) { return r != Role::kBackground; }

// Whether `other` stands within ahead_m in front of `v` (v's box stretched forward touches it).
bool blocks(const VehicleState& v, const VehicleState& other, double ahead_m) {
  OrientedBox2 reach = v.box();
  reach.length_m += ahead_m;
  reach.center += 0.5 * ahead_m * v.pose.forward();
  return boxes_intersect(reach, other.box());
}

// Half-diagonal of a box: two boxes farther apart than the sum cannot touch (cheap pre-test).
double bounding_radius_m(const VehicleState& v) { return 0.5 * std::hypot(v.length_m, v.width_m); }

}  // namespace

Metrics::Metrics(MetricsParams params)
    : params_(params), closest_m_(std::numeric_limits<double>::infinity()),
      ssm_(params.ego_vs_all ? params.ego_crossing_deg : 0.0) {
  AC_CHECK_GE(params_.series_period_s, 0.0);
  AC_CHECK_GE(params_.deadlock_after_s, 0.0);
}

void Metrics::observe(const WorldSnapshot& world) {
  if (last_time_) AC_CHECK_LT(last_time_->ns, world.time.ns);
  last_time_ = world.time;
  ++steps_;
  const double t_s = world.time.seconds();
  check_contacts(world, t_s);
  update_closest(world, t_s);
  update_deadlock(world, t_s);
  update_ssm(world, t_s);
  sample_series(world, t_s);
}

void Metrics::update_ssm(const WorldSnapshot& world, double t_s) {
  for (const auto& e : world.vehicles) {
    if (e.role != Role::kEgo) continue;
    if (params_.ego_vs_all) {
      const MovingBox me = moving_box(e);
      ssm_.observe_ego(t_s, me);
      for (const auto& c : world.vehicles)
        if (c.id != e.id && std::hypot(c.pose.x_m - e.pose.x_m, c.pose.y_m - e.pose.y_m) <= params_.ego_ssm_range_m)
          ssm_.observe(t_s, me, c.id.value, moving_box(c));
      continue;
    }
    for (const auto& c : world.vehicles)
      if (c.role == Role::kCollider) ssm_.observe(t_s, moving_box(e), c.id.value, moving_box(c));
  }
}

void Metrics::check_contacts(const WorldSnapshot& world, double t_s) {
  // Every pair with at least one scenario actor: actor-actor and background-actor. Background
  // vehicles among themselves are SUMO's business (it runs with --collision.action none).
  std::set<std::pair<int, int>> touching;
  const auto& vs = world.vehicles;
  for (std::size_t i = 0; i < vs.size(); ++i) {
    for (std::size_t j = i + 1; j < vs.size(); ++j) {
      const VehicleState& a = vs[i];
      const VehicleState& b = vs[j];
      if (!is_actor(a.role) && !is_actor(b.role)) continue;
      const double centre_gap = std::hypot(a.pose.x_m - b.pose.x_m, a.pose.y_m - b.pose.y_m);
      if (centre_gap > bounding_radius_m(a) + bounding_radius_m(b)) continue;
      if (!boxes_intersect(a.box(), b.box())) continue;
      const bool a_first = a.id < b.id;
      const VehicleState& lo = a_first ? a : b;
      const VehicleState& hi = a_first ? b : a;
      const std::pair<int, int> key{lo.id.value, hi.id.value};
      touching.insert(key);
      if (touching_.count(key)) continue;  // still the same contact
      contacts_.push_back({t_s, lo.name, hi.name, lo.role, hi.role});
      if (!first_contact_) first_contact_ = t_s;
      const bool counts = params_.crash_requires_ego ? (lo.role == Role::kEgo || hi.role == Role::kEgo)
                                                     : true;
      if (counts && !crash_time_) crash_time_ = t_s;
    }
  }
  touching_ = std::move(touching);
}

void Metrics::update_closest(const WorldSnapshot& world, double t_s) {
  for (const auto& e : world.vehicles) {
    if (e.role != Role::kEgo) continue;
    for (const auto& c : world.vehicles) {
      if (params_.ego_vs_all ? c.id == e.id : c.role != Role::kCollider) continue;
      if (params_.ego_vs_all &&  // cheap pre-test: the boxes cannot be closer than this
          std::hypot(c.pose.x_m - e.pose.x_m, c.pose.y_m - e.pose.y_m) - bounding_radius_m(e) - bounding_radius_m(c) >= closest_m_)
        continue;
      const double d = box_distance(e.box(), c.box());
      if (d < closest_m_) {
        closest_m_ = d;
        closest_t_ = t_s;
      }
    }
  }
}

void Metrics::update_deadlock(const WorldSnapshot& world, double t_s) {
  // Deadlock: the ego and a collider that stands in its way (or in whose way it stands) are both
  // stopped, for longer than deadlock_after_s, without moving progress_m from where they stopped and
  // without a crash (chapter 4, overtaking: "both vehicles stop ... neither makes progress"). Others
  // stopped elsewhere (a queue behind the collider, a car waiting at a stop line) are not.
  if (deadlock_time_) return;  // sticky: the standoff happened
  const VehicleState* ego = nullptr;
  for (const auto& v : world.vehicles)
    if (v.role == Role::kEgo) ego = &v;
  const VehicleState* blocking = nullptr;
  if (ego && ego->speed_mps < params_.stopped_speed_mps && !crashed()) {
    for (const auto& c : world.vehicles) {
      if (c.role != Role::kCollider || c.speed_mps >= params_.stopped_speed_mps) continue;
      if (blocks(*ego, c, params_.block_ahead_m) || blocks(c, *ego, params_.block_ahead_m)) {
        blocking = &c;
        break;
      }
    }
  }
  if (!blocking) {
    stopped_since_.reset();
    return;
  }
  std::vector<std::pair<double, double>> positions{{ego->pose.x_m, ego->pose.y_m},
                                                   {blocking->pose.x_m, blocking->pose.y_m}};
  bool progressed = stopped_anchor_.size() != positions.size();
  for (std::size_t k = 0; !progressed && k < positions.size(); ++k) {
    progressed = std::hypot(positions[k].first - stopped_anchor_[k].first,
                            positions[k].second - stopped_anchor_[k].second) > params_.progress_m;
  }
  if (!stopped_since_ || progressed) {
    stopped_since_ = t_s;
    stopped_anchor_ = std::move(positions);
    return;
  }
  if (t_s - *stopped_since_ > params_.deadlock_after_s) deadlock_time_ = t_s;
}

void Metrics::sample_series(const WorldSnapshot& world, double t_s) {
  const Time period = Time::from_seconds(params_.series_period_s);
  if (last_sample_ && world.time - *last_sample_ < period) return;
  last_sample_ = world.time;
  for (const auto& v : world.vehicles) {
    if (!is_actor(v.role) && !params_.series_all_vehicles) continue;
    series_.push_back({t_s, v.name, v.pose.x_m, v.pose.y_m, v.pose.heading_rad, v.speed_mps});
  }
}

RunResult Metrics::result(bool ego_cleared) const {
  RunResult r;
  r.closest_distance_m = closest_m_;
  r.crash_time_s = crash_time_;
  const SsmSummary s = ssm_.summary();
  r.min_ttc_s = s.min_ttc_s;
  r.pet_s = s.pet_s;
  r.max_drac_mps2 = s.max_drac_mps2;
  r.closest_in_conflict_m = s.closest_in_conflict_m;
  r.outcome = classify({crashed(), deadlocked(), ego_cleared, s}, params_.classify);
  return r;
}

}  // namespace autocast::results
