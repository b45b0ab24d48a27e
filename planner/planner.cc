#include "planner/planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <tuple>

namespace autocast::planner {

namespace {

// How far ahead along the route a plan at speed_mps reaches (Planner::plan's goal, and its last step).
double lookahead_m(const PlannerParams& P, double speed_mps) {
  return std::max(P.plan_min_m, P.plan_time_s * std::max(P.speed.target_speed_mps, speed_mps)) + P.search.max_step_m +
         P.grid_margin_m;
}

// How far round the route the moving window reaches: the sensor's range, at least the grid margin.
double window_reach_m(const PlannerParams& P) { return std::max(P.grid_margin_m, P.sensor_range_m); }

// Bounding box of the route between s0 and s1.
std::pair<Eigen::Vector2d, Eigen::Vector2d> span_box(const ReferencePath& route, double s0, double s1) {
  Eigen::Vector2d lo = route.point_at(s0), hi = lo;
  const Eigen::Vector2d end = route.point_at(s1);
  lo = lo.cwiseMin(end), hi = hi.cwiseMax(end);
  const auto& s = route.s();
  for (auto i = static_cast<std::size_t>(std::upper_bound(s.begin(), s.end(), s0) - s.begin()); i < s.size() && s[i] < s1; ++i)
    lo = lo.cwiseMin(route.points()[i]), hi = hi.cwiseMax(route.points()[i]);
  return {lo, hi};
}

// The moving window for the ego at route position s_m at speed_mps: the route from grid_margin_m behind
// to twice the plan's reach ahead, grown by window_reach_m, with its corners on the lattice of the full
// route grid (every window's cells are cells of that grid, whatever the ego's position).
std::pair<Eigen::Vector2d, Eigen::Vector2d> window_box(const ReferencePath& route, const PlannerParams& P,
                                                       const Eigen::Vector2d& lattice, double s_m, double speed_mps) {
  auto [lo, hi] = span_box(route, s_m - P.grid_margin_m, s_m + 2 * lookahead_m(P, speed_mps));
  const Eigen::Vector2d r = Eigen::Vector2d::Constant(window_reach_m(P));
  const auto snap = [&](const Eigen::Vector2d& p, bool up) -> Eigen::Vector2d {
    const Eigen::Vector2d k = (p - lattice) / P.cell_m;
    const Eigen::Vector2d n = up ? Eigen::Vector2d(k.array().ceil()) : Eigen::Vector2d(k.array().floor());
    return lattice + P.cell_m * n;
  };
  return {snap(lo - r, false), snap(hi + r, true)};
}

}  // namespace

Expected<Planner> Planner::create(const RoadNetwork& net, ReferencePath route, const PlannerParams& params) {
  if (route.empty()) return Error{"planner: empty route, expected at least two distinct points"};
  Eigen::Vector2d lo = route.points().front(), hi = lo;
  for (const auto& p : route.points()) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector2d m(params.grid_margin_m, params.grid_margin_m);
  if (!(params.cell_m > 0)) return Error{"planner grid: cell_m = " + std::to_string(params.cell_m) + ", expected > 0"};
  auto road = std::make_shared<const RoadRaster>(net);
  // The grid over the whole route (what the planner always had) when it is no larger than a window
  // round the ego: every route that fits such a window plans as before. A window's span of the route
  // is at most span_m long, so its box is at most span_m + 2 reach on a side.
  const double full = grid_cells(lo - m, hi + m, params.cell_m);
  const auto [w_lo, w_hi] = window_box(route, params, lo - m, 0.0, params.speed.target_speed_mps);
  const double window0 = grid_cells(w_lo, w_hi, params.cell_m);
  const double span_m = params.grid_margin_m + 2 * lookahead_m(params, params.speed.target_speed_mps);
  const double side_cells = std::ceil((span_m + 2 * window_reach_m(params)) / params.cell_m) + 2;
  const double worst = side_cells * side_cells;
  const auto limit = static_cast<double>(params.max_grid_cells);
  if (full <= limit && (full <= window0 || worst > limit)) {
    AC_ASSIGN_OR_RETURN(DrivableGrid grid, road->grid(lo - m, hi + m, params.cell_m, params.max_grid_cells));
    grid.keep_off_road_edge(params.obstacles.ego_half_width_m - params.road_overhang_m);
    return Planner(std::move(grid), std::move(route), params);
  }
  if (worst > limit) {
    const auto n = [](double v) { return std::to_string(static_cast<std::int64_t>(std::round(v))); };
    return Error{"planner grid: the route's area needs " + n(full) + " cells and a window moving with the ego up to " +
                 n(worst) + " (" + n(span_m) + " m of route grown by " + n(window_reach_m(params)) + " m, cells of " +
                 std::to_string(params.cell_m).substr(0, 4) + " m), over the limit of " + n(limit) +
                 "; lower lidar.range_m (the window's reach round the route, now " + n(params.sensor_range_m) +
                 " m) or the vehicle's speed (the window spans twice the planning distance ahead, " +
                 std::to_string(params.plan_time_s).substr(0, 4) + " s at " + std::to_string(params.speed.target_speed_mps).substr(0, 5) +
                 " m/s)"};
  }
  AC_ASSIGN_OR_RETURN(DrivableGrid grid, road->grid(w_lo, w_hi, params.cell_m, params.max_grid_cells));
  grid.keep_off_road_edge(params.obstacles.ego_half_width_m - params.road_overhang_m);
  Planner p(std::move(grid), std::move(route), params);
  p.road_ = std::move(road);
  p.lattice_ = lo - m;
  return p;
}

Planner::Planner(DrivableGrid road, ReferencePath route, const PlannerParams& params)
    : params_(params), route_(std::move(route)), grid_(std::move(road)) {
  field_ = RouteField(grid_, route_);
}

bool Planner::follow_ego(const EgoState& ego) {
  const PlannerParams& P = params_;
  const Eigen::Vector2d at = ego.pose.position();
  const double s = last_s_ ? route_.project(at, *last_s_ - 10.0, *last_s_ + 60.0).s_m : route_.project(at).s_m;
  // What this tick needs: the sensor's reach round the ego's place on the route (not round the ego:
  // pulled out to overtake, it would stick out of every window by its offset), and the route to the
  // plan's reach ahead with the grid margin round it.
  const Eigen::Vector2d g_lo = grid_.origin(), g_hi = g_lo + grid_.cell_m() * Eigen::Vector2d(grid_.nx(), grid_.ny());
  const auto inside = [&](const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
    return lo.x() >= g_lo.x() && lo.y() >= g_lo.y() && hi.x() <= g_hi.x() && hi.y() <= g_hi.y();
  };
  const Eigen::Vector2d reach = Eigen::Vector2d::Constant(window_reach_m(P));
  const Eigen::Vector2d margin = Eigen::Vector2d::Constant(P.grid_margin_m);
  const auto [r_lo, r_hi] = span_box(route_, s, s + lookahead_m(P, ego.speed_mps));
  const Eigen::Vector2d here = route_.point_at(s);
  if (inside(here - reach, here + reach) && inside(r_lo - margin, r_hi + margin)) return false;
  auto [lo, hi] = window_box(route_, P, lattice_, s, ego.speed_mps);
  // Faster than the target speed, the window may outgrow the limit: then one for the target speed
  // (the size create checked), whose far end the plan may reach before the next rebuild.
  if (grid_cells(lo, hi, P.cell_m) > static_cast<double>(P.max_grid_cells))
    std::tie(lo, hi) = window_box(route_, P, lattice_, s, P.speed.target_speed_mps);
  if (!road_->fill(grid_, lo, hi, P.cell_m, P.max_grid_cells)) return false;  // cannot happen for a window create accepted
  grid_.keep_off_road_edge(P.obstacles.ego_half_width_m - P.road_overhang_m);
  field_.build(grid_, route_);
  ++rebuilds_;
  return true;
}

namespace {

// The ego itself may come back as a received object (another vehicle saw it).
bool is_self(const Eigen::Vector2d& c, const EgoState& ego, double margin) {
  const OrientedBox2 own{ego.pose.position(), ego.length_m + 2 * margin, ego.width_m + 2 * margin, ego.pose.heading_rad};
  return own.contains(c);
}

// A view of the ego (another's object of it, or a face of it) lies within its body grown by margin; an
// object reaching beyond that is something else, even when its centre is near (a truck and the car
// beside it seen as one blob centred on the ego's side: dropping it emptied the grid ahead).
bool is_self(const OrientedBox2& box, const EgoState& ego, double margin) {
  const auto corners = box.corners();
  return std::all_of(corners.begin(), corners.end(), [&](const Eigen::Vector2d& c) { return is_self(c, ego, margin); });
}

// A car predicted at constant velocity does not drive through a standing one: it queues behind it
// (the oncoming stream behind a car that stopped for the ego; predicted through it, the followers
// were conflicts that stopped the ego halfway round the truck). Standing objects that overlap its box
// at the start are parts of itself.
void stop_behind_statics(PredictedObject& o, const std::vector<perception::Track>& statics) {
  std::vector<const OrientedBox2*> ahead;
  for (const auto& s : statics)
    if (!boxes_intersect(o.boxes.front(), s.box)) ahead.push_back(&s.box);
  for (std::size_t k = 1; k < o.boxes.size(); ++k) {
    if (std::none_of(ahead.begin(), ahead.end(), [&](const OrientedBox2* b) { return boxes_intersect(o.boxes[k], *b); }))
      continue;
    for (std::size_t j = k; j < o.boxes.size(); ++j) o.boxes[j] = o.boxes[k - 1], o.speeds_mps[j] = 0.0;
    return;
  }
}

// The track's velocity replaced by its component along the lane direction (of the lanes covering its
// centre) nearest to it, when one is within 45 degrees; otherwise (a junction, across lanes) as is.
perception::Track along_lane(perception::Track t, const DrivableGrid& grid) {
  const int c = grid.cell_of(t.box.center);
  const double speed = t.velocity_mps.norm();
  if (c < 0 || speed < 1e-6) return t;
  const double heading = std::atan2(t.velocity_mps.y(), t.velocity_mps.x());
  double best = kPi / 4;
  std::optional<double> lane;
  for (int k = 0; k < grid.lane_count(c); ++k) {
    const double d = std::abs(wrap_angle(grid.lane_heading(c, k) - heading));
    if (d < best) best = d, lane = grid.lane_heading(c, k);
  }
  if (!lane) return t;
  t.velocity_mps = speed * std::cos(best) * Eigen::Vector2d(std::cos(*lane), std::sin(*lane));
  // The box turned onto the lane too (a box seen across, one face's, turned with its sides swapped):
  // prediction moves a car along its box's axis.
  if (std::abs(std::sin(t.box.heading_rad - *lane)) > std::sin(kPi / 4)) std::swap(t.box.length_m, t.box.width_m);
  t.box.heading_rad = *lane;
  return t;
}

// Behind the ego and going the same way: the follower's job to keep its distance, not ours.
bool is_following(const Eigen::Vector2d& c, const Eigen::Vector2d& vel, const EgoState& ego) {
  const Eigen::Vector2d rel = ego.pose.to_body(c);
  if (rel.x() >= -ego.length_m / 2) return false;
  if (vel.norm() < 1e-3) return false;
  return std::abs(wrap_angle(std::atan2(vel.y(), vel.x()) - ego.pose.heading_rad)) < kPi / 3;
}

// Lateral offset (from the reference, + left) of the lane a lane change moves into, at route position
// s_m: beside the reference before the change, on it after.
double target_lane_d(const LaneChange& c, double s_m) {
  if (s_m <= c.start_s_m) return c.offset_m;
  if (s_m >= c.end_s_m) return 0.0;
  const double t = (s_m - c.start_s_m) / (c.end_s_m - c.start_s_m);
  return c.offset_m * (1 - t * t * (3 - 2 * t));
}

// Fallback path along the reference from the ego's pose (route end, or a start outside the grid).
PathResult reference_remainder(const ReferencePath& ref, const Pose2& start, double s0, double s1, double step) {
  PathResult r;
  r.points.push_back(PathPoint{start, 0.0, 0.0, false});
  double s_path = 0.0;
  Eigen::Vector2d prev = start.position();
  for (double s = s0 + step; s <= s1 + 1e-9; s += step) {
    const Eigen::Vector2d q = ref.point_at(s);
    const double ds = (q - prev).norm();
    if (ds < 1e-6) continue;
    s_path += ds;
    const Eigen::Vector2d d = q - prev;
    r.points.push_back(PathPoint{Pose2{q.x(), q.y(), std::atan2(d.y(), d.x())}, s_path, 0.0, false});
    prev = q;
  }
  return r;
}

// Pose on the resampled path at arc length s (linear between stations).
Pose2 pose_on(const Resampled& r, double s) {
  if (s <= r.s_m.front()) return r.poses.front();
  if (s >= r.s_m.back()) return r.poses.back();
  const auto it = std::upper_bound(r.s_m.begin(), r.s_m.end(), s);
  const std::size_t j = static_cast<std::size_t>(it - r.s_m.begin());
  const double span = r.s_m[j] - r.s_m[j - 1];
  const double u = span > 1e-9 ? (s - r.s_m[j - 1]) / span : 1.0;
  const Pose2& a = r.poses[j - 1];
  const Pose2& b = r.poses[j];
  return Pose2{a.x_m + u * (b.x_m - a.x_m), a.y_m + u * (b.y_m - a.y_m), wrap_angle(a.heading_rad + u * wrap_angle(b.heading_rad - a.heading_rad))};
}

// Whether the object's predicted centre line crosses the ego's path at more than `angle` to the ego's
// route there (a junction crossing or a left turn across the opposite lane), rather than running
// along it (the oncoming lane an overtaking car pulls into, which its A* path may enter steeply round
// the truck: there the body beside the lane is no near miss to avoid).
bool path_crosses(const Resampled& r, const ReferencePath& route, const PredictedObject& o, double angle_rad) {
  const double sin_min = std::sin(angle_rad);
  for (std::size_t i = 0; i + 1 < r.poses.size(); ++i) {
    const Eigen::Vector2d a = r.poses[i].position(), da = r.poses[i + 1].position() - a;
    for (std::size_t k = 0; k + 1 < o.boxes.size(); ++k) {
      const Eigen::Vector2d b = o.boxes[k].center, db = o.boxes[k + 1].center - b;
      const double den = da.x() * db.y() - da.y() * db.x();
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d ab = b - a;
      const double u = (ab.x() * db.y() - ab.y() * db.x()) / den, v = (ab.x() * da.y() - ab.y() * da.x()) / den;
      if (u < 0 || u > 1 || v < 0 || v > 1) continue;
      const double h = route.heading_at(route.project(a + u * da).s_m);
      return std::abs(std::sin(std::atan2(db.y(), db.x()) - h)) > sin_min;
    }
  }
  return false;
}

// The last point at or before `from_s` (10 cm steps back) where the ego's body keeps `clearance` from
// every predicted box of `o`; 0 if none.
double clear_of(const Resampled& r, double from_s, const EgoState& ego, const PredictedObject& o, double clearance) {
  for (double s = from_s; s > 0.0; s -= 0.1) {
    const Pose2 q = pose_on(r, s);
    const OrientedBox2 body{q.position(), ego.length_m, ego.width_m, q.heading_rad};
    if (std::none_of(o.boxes.begin(), o.boxes.end(), [&](const OrientedBox2& b) { return boxes_within(body, b, clearance - 1e-9); }))
      return s;
  }
  return 0.0;
}

}  // namespace

double lane_change_length_m(const PlannerParams& P) {
  return P.lane_change_s * std::max(P.speed.target_speed_mps, P.search.min_speed_for_curvature_mps);
}

Trajectory continue_along_route(const Trajectory& t, const ReferencePath& route, Time until, double step_m) {
  if (t.empty() || route.empty() || step_m <= 0) return t;
  const Waypoint last = t.waypoints.back();
  if (last.speed_mps < 0.1 || last.time >= until) return t;
  const PathProjection pr = route.project(last.pose.position());
  Trajectory out = t;
  for (double s = pr.s_m + step_m; s <= route.length_m(); s += step_m) {
    const Time when = last.time + Time::from_seconds((s - pr.s_m) / last.speed_mps);
    if (when > until) break;
    const double h = route.heading_at(s);
    const Eigen::Vector2d q = route.point_at(s) + pr.d_m * Eigen::Vector2d(-std::sin(h), std::cos(h));
    out.waypoints.push_back(Waypoint{Pose2{q.x(), q.y(), h}, when, last.speed_mps});
  }
  return out;
}

Plan Planner::plan(Time now, const EgoState& ego, const std::vector<perception::Track>& tracks,
                   const std::vector<ReceivedTrajectory>& received) {
  const PlannerParams& P = params_;
  Plan out;
  out.time = now;
  if (road_) out.grid_moved = follow_ego(ego);

  // Progress along the route, continuous from the previous tick.
  const PathProjection pr = last_s_ ? route_.project(ego.pose.position(), *last_s_ - 10.0, *last_s_ + 60.0)
                                    : route_.project(ego.pose.position());
  last_s_ = pr.s_m;
  out.route_s_m = pr.s_m;
  const double dist = std::max(P.plan_min_m, P.plan_time_s * std::max(P.speed.target_speed_mps, ego.speed_mps));

  // A lane change of the route within the plan's reach, the ego on its edge and not yet in its
  // target lane (a quarter of a lane from its centre): the traffic coming up behind in the target
  // lane is the ego's to give way to, not the follower's job like a car behind in its own lane.
  const LaneChange* change = nullptr;
  for (const LaneChange& c : route_.lane_changes())
    if (c.edge_end_s_m >= pr.s_m && c.start_s_m <= pr.s_m + dist &&
        std::abs(pr.d_m - target_lane_d(c, pr.s_m)) > route_.width_at(pr.s_m) / 4) {
      change = &c;
      break;
    }
  // Those are predicted over the change's duration only: merging in front of a car that would reach
  // the ego later than that is its follower's to brake for (over the whole horizon at constant speed,
  // every car of a stream behind a slower ego closed every gap).
  ConflictParams behind = P.conflict;
  behind.horizon_s = std::min(behind.horizon_s, P.lane_change_s);
  enum class Follower { kNo, kIgnored, kTargetLane };
  const auto follower = [&](const Eigen::Vector2d& c, const Eigen::Vector2d& vel) {
    if (!P.ignore_following || !is_following(c, vel, ego)) return Follower::kNo;
    if (!change) return Follower::kIgnored;
    const PathProjection o = route_.project(c, pr.s_m - 2 * dist, pr.s_m);
    return std::abs(o.d_m - target_lane_d(*change, o.s_m)) > route_.width_at(o.s_m) / 2 ? Follower::kIgnored
                                                                                           : Follower::kTargetLane;
  };

  // Objects: static ones into the grid, moving ones to conflict prediction.
  std::vector<perception::Track> statics;
  for (const auto& t : tracks) {
    if (is_self(t.box, ego, P.self_filter_margin_m)) continue;
    if (t.velocity_mps.norm() < P.obstacles.moving_speed_mps) {
      statics.push_back(t);
      continue;
    }
    const Follower f = follower(t.box.center, t.velocity_mps);
    if (f == Follower::kIgnored) continue;
    out.predicted.push_back(predict_track(P.predict_along_lanes ? along_lane(t, grid_) : t, now,
                                          f == Follower::kTargetLane ? behind : P.conflict));
  }
  for (auto& o : out.predicted) stop_behind_statics(o, statics);
  for (const auto& r : received) {
    if (r.sender == ego.id || r.trajectory.empty()) continue;
    const Pose2 q = r.trajectory.at(now);
    const double v = r.trajectory.waypoints.front().speed_mps;
    const Eigen::Vector2d vel = v * q.forward();
    if (is_self(q.position(), ego, 0.0)) continue;
    const Follower f = follower(q.position(), vel);
    if (f == Follower::kIgnored) continue;
    out.predicted.push_back(predict_trajectory(r.trajectory, r.sender, r.length_m, r.width_m, now,
                                               f == Follower::kTargetLane ? behind : P.conflict));
  }
  grid_.clear_obstacles();
  ObstacleParams op = P.obstacles;
  op.ego_half_width_m = ego.width_m / 2;
  const BodyDiscs discs = body_discs(ego.length_m, ego.width_m);
  op.body_radius_m = discs.radius_m;
  grid_.block_tracks(statics, now, op);
  out.blocked_cells = grid_.blocked_count();

  // A lane change at speed, searched as the pull-out is: the curvature limit at the ego's speed let
  // the search take the sharpest arc it allows, the speed profile (a lower lateral limit) slowed for
  // it, and the next search allowed a sharper arc still (20 m/s down to 10 in one change). During a
  // change it plans arcs the profile allows at the target speed, and with heading bins fine enough
  // that such an arc's primitive leaves its straight sibling's bin (at 6 m primitives and 5 degree
  // bins, the search could hardly turn above ~15 m/s).
  double search_speed = ego.speed_mps;
  const auto change_search = [&](SearchParams& sp, double& v) {
    v = std::max(ego.speed_mps, P.speed.target_speed_mps) *
        std::sqrt(P.search.max_lateral_accel_mps2 / std::min(P.search.max_lateral_accel_mps2, P.speed.max_lateral_accel_mps2));
    const double turn_rad = max_curvature(v, sp) * sp.max_step_m;
    sp.heading_bins = std::max(sp.heading_bins, static_cast<int>(std::ceil(2 * kPi / (0.8 * turn_rad))));
  };
  const double L = route_.length_m();
  const double goal_cap = L - P.search.max_step_m - 1.0;  // the last primitive must still end on the lane
  out.goal_s_m = std::min(goal_cap, pr.s_m + dist);
  const bool to_route_end = pr.s_m + dist >= goal_cap;

  if (out.goal_s_m - pr.s_m < 2 * P.search.max_step_m || grid_.cell_of(ego.pose.position()) < 0) {
    out.path = reference_remainder(route_, ego.pose, pr.s_m, L, P.speed.waypoint_spacing_m);
    out.path.found = true;
  } else {
    SearchParams sp = P.search;
    sp.body_offset_m = discs.offset_m;
    if (change) change_search(sp, search_speed);
    out.path = search_path(grid_, field_, route_, ego.pose, search_speed, out.goal_s_m, sp);
    if (!out.path.found)
      if (PathResult kept = continue_path(grid_, last_path_, ego.pose, sp); kept.found) out.path = std::move(kept);
    // Dead end at full clearance (a truck's box grew or turned a little while the car pulled out
    // close past its corner, and no forward way was left without reversing): creep on with less.
    if (!out.path.found && P.crawl_speed_mps > 0 && ego.speed_mps <= P.crawl_speed_mps) {
      ObstacleParams tight = op;
      tight.clearance_m = std::min(op.clearance_m, P.crawl_clearance_m);
      grid_.clear_obstacles();
      grid_.block_tracks(statics, now, tight);
      if (PathResult crawl = search_path(grid_, field_, route_, ego.pose, ego.speed_mps, out.goal_s_m, sp); crawl.found) {
        out.path = std::move(crawl);
        out.crawl = true;
      }
      grid_.clear_obstacles();
      grid_.block_tracks(statics, now, op);
    }
  }
  last_path_ = out.path;
  // Stop at the end of the path when it is the route's end or a partial (blocked) path. A partial
  // path is cut to the planned stopping distance: with no way to the goal, drive no further into the
  // gap than stopping needs (followed to its end, it led a pulling-out ego into the dead end behind
  // the truck, where it could no longer turn out without reversing).
  std::optional<double> end_speed;
  if (!out.path.found || to_route_end) end_speed = 0.0;
  if (!out.path.found && out.path.points.size() > 2) {
    const double stop_m = ego.speed_mps * ego.speed_mps / (2 * P.speed.stop_decel_mps2) + P.speed.waypoint_spacing_m;
    auto past = std::find_if(out.path.points.begin() + 2, out.path.points.end(), [&](const PathPoint& q) { return q.s_m > stop_m; });
    out.path.points.erase(past, out.path.points.end());
  }

  SpeedParams speed = P.speed;
  if (out.crawl) speed.target_speed_mps = std::min(speed.target_speed_mps, P.crawl_speed_mps);
  // How far the vehicle runs at the physical braking limit from its speed now.
  const double brake_m = ego.speed_mps * ego.speed_mps / (2 * P.speed.brake_mps2);
  const auto resample = [&](const PathResult& path, bool stops) {
    Resampled r = resample_path(path.points, P.speed.waypoint_spacing_m);
    // The path may be shorter than the braking distance (blocked right ahead): the vehicle cannot
    // stop at its end, so the plan shows the overshoot straight ahead at the braking limit.
    if (const double extra = brake_m - r.s_m.back(); stops && extra > 1e-3) {
      const Pose2 e = r.poses.back();
      r.poses.push_back(Pose2{e.x_m + extra * std::cos(e.heading_rad), e.y_m + extra * std::sin(e.heading_rad), e.heading_rad});
      r.s_m.push_back(brake_m);
      r.curvature_1pm.push_back(0.0);
    }
    return r;
  };
  Resampled rs = resample(out.path, end_speed.has_value());
  const auto v_nom = speed_profile(rs.s_m, rs.curvature_1pm, ego.speed_mps, std::nullopt, end_speed, speed);
  out.nominal = make_trajectory(rs, v_nom, now, speed);
  out.conflict = first_conflict(out.nominal, trajectory_s(out.nominal), ego.length_m, ego.width_m, out.predicted,
                                P.conflict);
  // Giving way during a lane change: braking while it steers across into the lane of the car it
  // gives way to put it beside that car. Instead it drives on in its old lane (to that lane's end)
  // while that plan meets its first conflict later or none; the change is tried again every tick.
  if (change && out.conflict && !out.crawl && grid_.cell_of(ego.pose.position()) >= 0) {
    const auto k = change - route_.lane_changes().data();
    if (keep_change_ != k || keep_grid_ != rebuilds_) {
      if (keep_change_ != k) keep_route_ = route_.keeping_lane(static_cast<std::size_t>(k));
      keep_field_.build(grid_, keep_route_);
      keep_change_ = k, keep_grid_ = rebuilds_;
    }
    const PathProjection kp = keep_route_.project(ego.pose.position(), pr.s_m - 10.0, pr.s_m + 60.0);
    const double k_cap = keep_route_.length_m() - P.search.max_step_m - 1.0;
    const double k_goal = std::min(k_cap, kp.s_m + dist);
    PathResult kpath;
    if (k_goal - kp.s_m < 2 * P.search.max_step_m) {
      kpath = reference_remainder(keep_route_, ego.pose, kp.s_m, keep_route_.length_m(), P.speed.waypoint_spacing_m);
      kpath.found = true;
    } else {
      SearchParams sp = P.search;
      sp.body_offset_m = discs.offset_m;
      change_search(sp, search_speed);
      kpath = search_path(grid_, keep_field_, keep_route_, ego.pose, search_speed, k_goal, sp);
    }
    if (kpath.found && kpath.points.size() >= 2) {
      const std::optional<double> k_end = kp.s_m + dist >= k_cap ? std::optional<double>(0.0) : std::nullopt;
      Resampled krs = resample(kpath, k_end.has_value());
      // Waiting for a gap, it drifts back against the car it gives way to (at the same speed as a
      // stream, the gap beside it would never change).
      SpeedParams kspeed = speed;
      const PredictedObject& other = out.predicted[out.conflict->object];
      const double v_other = other.speeds_mps.empty() ? 0.0 : other.speeds_mps.front();
      kspeed.target_speed_mps = std::clamp(v_other - P.lane_change_drift_mps, 0.0, speed.target_speed_mps);
      const auto kv = speed_profile(krs.s_m, krs.curvature_1pm, ego.speed_mps, std::nullopt, k_end, kspeed);
      Trajectory knom = make_trajectory(krs, kv, now, kspeed);
      auto kc = first_conflict(knom, trajectory_s(knom), ego.length_m, ego.width_m, out.predicted, P.conflict);
      if (!kc || kc->s_m > out.conflict->s_m) {
        out.path = std::move(kpath);
        last_path_ = out.path;
        rs = std::move(krs);
        out.nominal = std::move(knom);
        out.conflict = kc;
        end_speed = k_end;
        out.kept_lane = true;
      }
    }
  }
  // A predicted conflict that vanishes for a moment (a shared object not refreshed for a few
  // intervals, a track re-created under a new id whose velocity is not yet trusted) is held at the
  // same place along the route for conflict_hold_s; otherwise the ego sets off toward it and, when
  // it reappears, is too close to stop short of the other's path.
  if (out.conflict) {
    double stop = out.conflict->s_m - P.stop_margin_m;
    const PredictedObject& other = out.predicted[out.conflict->object];
    if (P.yield_clearance_m > 0 && stop > 0 && path_crosses(rs, route_, other, P.crossing_angle_deg * kPi / 180.0))
      stop = clear_of(rs, stop, ego, other, P.yield_clearance_m);
    out.stop_s_m = std::max(0.0, stop);
    held_ = HeldConflict{*out.conflict, pr.s_m + out.conflict->s_m, pr.s_m + *out.stop_s_m, now + Time::from_seconds(P.conflict_hold_s)};
  } else if (held_ && now <= held_->until && held_->route_s_m > pr.s_m) {
    out.conflict = held_->conflict;
    out.conflict->s_m = held_->route_s_m - pr.s_m;
    out.stop_s_m = std::max(0.0, held_->stop_route_s_m - pr.s_m);
  } else {
    held_.reset();
  }
  if (out.conflict) {
    insert_waypoint_at(rs, *out.stop_s_m);  // the trajectory ends exactly at the stop, not at the next station
    // Too close to stop there: the profile brakes at the limit; end it where that brake ends.
    insert_waypoint_at(rs, brake_m);
    const auto v = speed_profile(rs.s_m, rs.curvature_1pm, ego.speed_mps, out.stop_s_m, end_speed, speed);
    out.trajectory = make_trajectory(rs, v, now, speed);
  } else {
    out.trajectory = out.nominal;
  }
  // Already (almost) standing at the stop (a conflict's, or the end of a blocked path): hold here
  // rather than creep toward the next waypoint; replanned every tick, the braking-limit overshoot of a
  // stop this close moved a waiting car a few millimetres per tick, into whatever blocked it.
  const double brake_here_m = brake_m + 1e-3;
  const bool at_stop = out.stop_s_m ? *out.stop_s_m <= brake_here_m
                                    : !out.path.found && (out.path.points.empty() || out.path.points.back().s_m <= brake_here_m);
  if (ego.speed_mps < 0.5 && at_stop)
    out.trajectory.waypoints = {Waypoint{ego.pose, now, 0.0}, Waypoint{ego.pose, now + Time::from_seconds(P.speed.hold_horizon_s), 0.0}};
  return out;
}

}  // namespace autocast::planner
