#include "tools/studies/generator.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <variant>

#include "sim/core/geometry.h"
#include "sim/core/rng.h"

namespace autocast::scheduler {
namespace {

using Vec = Eigen::Vector2d;

struct Param {
  const char* key;
  std::variant<double IntersectionConfig::*, int IntersectionConfig::*> field;
};

const Param kParams[] = {
    {"domain_radius_m", &IntersectionConfig::domain_radius_m},
    {"lanes_per_direction", &IntersectionConfig::lanes_per_direction},
    {"lane_width_m", &IntersectionConfig::lane_width_m},
    {"slot_spacing_m", &IntersectionConfig::slot_spacing_m},
    {"stop_line_m", &IntersectionConfig::stop_line_m},
    {"truck_fraction", &IntersectionConfig::truck_fraction},
    {"stopped_fraction", &IntersectionConfig::stopped_fraction},
    {"pedestrians_per_vehicle", &IntersectionConfig::pedestrians_per_vehicle},
    {"building_setback_m", &IntersectionConfig::building_setback_m},
    {"lidar_range_m", &IntersectionConfig::lidar_range_m},
    {"points_ref", &IntersectionConfig::points_ref},
    {"points_ref_distance_m", &IntersectionConfig::points_ref_distance_m},
    {"min_points", &IntersectionConfig::min_points},
    {"max_points", &IntersectionConfig::max_points},
    {"bytes_per_point", &IntersectionConfig::bytes_per_point},
    {"horizon_s", &IntersectionConfig::horizon_s},
    {"conflict_distance_m", &IntersectionConfig::conflict_distance_m},
    {"conflict_window_s", &IntersectionConfig::conflict_window_s},
    {"p_d50_m", &IntersectionConfig::p_d50_m},
    {"p_scale_m", &IntersectionConfig::p_scale_m},
    {"bandwidth_mbps", &IntersectionConfig::bandwidth_mbps},
    {"interval_ms", &IntersectionConfig::interval_ms},
    {"frames", &IntersectionConfig::frames},
};

enum class Kind { kCar, kTruck, kPedestrian };

struct Entity {
  ObjectId id{};  // what senders call it: the entity index, or the snapshot's vehicle id
  Kind kind = Kind::kCar;
  OrientedBox2 box;
  std::vector<Vec> path;  // predicted centre every kStepS over the horizon
};

constexpr double kStepS = 0.1;  // path sampling step: at 13 m/s, 1.3 m < the 2.5 m conflict distance

Vec left_of(const Vec& a) { return {-a.y(), a.x()}; }
Vec right_of(const Vec& a) { return {a.y(), -a.x()}; }

// Positions along a polyline at constant speed, every kStepS for `steps` + 1 samples.
std::vector<Vec> sample_polyline(const std::vector<Vec>& pts, double speed, int steps) {
  std::vector<Vec> out;
  out.reserve(static_cast<std::size_t>(steps) + 1);
  std::size_t seg = 0;
  double seg_done = 0.0;  // distance already walked within the current segment
  Vec cur = pts.front();
  out.push_back(cur);
  for (int s = 1; s <= steps; ++s) {
    double left = speed * kStepS;
    while (left > 0.0 && seg + 1 < pts.size()) {
      const double len = (pts[seg + 1] - pts[seg]).norm();
      const double rest = len - seg_done;
      if (left < rest) { seg_done += left; left = 0.0; }
      else { left -= rest; ++seg; seg_done = 0.0; }
    }
    if (seg + 1 < pts.size()) {
      const Vec d = pts[seg + 1] - pts[seg];
      const double len = d.norm();
      cur = len > 0.0 ? Vec(pts[seg] + d * (seg_done / len)) : pts[seg];
    } else {
      cur = pts.back();
    }
    out.push_back(cur);
  }
  return out;
}

// Does segment [p, q] cross the box? Liang-Barsky clipping in the box frame.
bool segment_hits_box(const Vec& p, const Vec& q, const OrientedBox2& b) {
  const double c = std::cos(b.heading_rad), s = std::sin(b.heading_rad);
  auto local = [&](const Vec& v) { const Vec d = v - b.center; return Vec(c * d.x() + s * d.y(), -s * d.x() + c * d.y()); };
  const Vec a = local(p), e = local(q), d = e - a;
  const double hx = b.length_m / 2, hy = b.width_m / 2;
  double t0 = 0.0, t1 = 1.0;
  const double pp[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double qq[4] = {a.x() + hx, hx - a.x(), a.y() + hy, hy - a.y()};
  for (int i = 0; i < 4; ++i) {
    if (pp[i] == 0.0) {
      if (qq[i] < 0.0) return false;
    } else {
      const double r = qq[i] / pp[i];
      if (pp[i] < 0.0) t0 = std::max(t0, r);
      else t1 = std::min(t1, r);
      if (t0 > t1) return false;
    }
  }
  return true;
}

// Steps 4-8 of the model (generator.h) on placed entities; the first nv entities are the vehicles
// (senders and receivers), the rest only objects.
Expected<GeneratedInstance> build_problem(const IntersectionConfig& cfg, const std::vector<Entity>& ents, std::size_t nv,
                                          const std::vector<OrientedBox2>& buildings, std::vector<VehicleId> ids,
                                          GeneratedInstance out, const char* what) {
  const int steps = static_cast<int>(std::ceil(cfg.horizon_s / kStepS));
  // 4. Visibility: seen[j][k] = fraction of 5 rays from j's LiDAR to k that are clear.
  const auto ne = ents.size();
  std::vector<double> seen(nv * ne, 0.0);
  std::vector<double> radius(ne);
  for (std::size_t k = 0; k < ne; ++k) radius[k] = 0.5 * std::hypot(ents[k].box.length_m, ents[k].box.width_m);
  for (std::size_t j = 0; j < nv; ++j) {
    const Vec src = ents[j].box.center;
    for (std::size_t k = 0; k < ne; ++k) {
      if (k == j) continue;
      const Vec dst = ents[k].box.center;
      if ((dst - src).norm() > cfg.lidar_range_m) continue;
      std::vector<Vec> targets{dst};
      for (const Vec& corner : ents[k].box.corners()) targets.push_back(dst + 0.8 * (corner - dst));
      int clear = 0;
      for (const Vec& tgt : targets) {
        bool blocked = false;
        for (const OrientedBox2& b : buildings) {
          if (segment_hits_box(src, tgt, b)) { blocked = true; break; }
        }
        for (std::size_t o = 0; o < nv && !blocked; ++o) {  // only vehicles occlude
          if (o == j || o == k) continue;
          if (point_segment_distance(ents[o].box.center, src, tgt) > radius[o]) continue;  // cheap reject
          blocked = segment_hits_box(src, tgt, ents[o].box);
        }
        clear += blocked ? 0 : 1;
      }
      seen[j * ne + k] = clear / static_cast<double>(targets.size());
    }
  }
  // 6. Relevance between entity k and vehicle j: paths meet within the distance and time window.
  const int window = static_cast<int>(std::floor(cfg.conflict_window_s / kStepS + 1e-9));
  const double d2max = cfg.conflict_distance_m * cfg.conflict_distance_m;
  auto relevant = [&](std::size_t k, std::size_t j) {
    const auto& pk = ents[k].path;
    const auto& pj = ents[j].path;
    for (int s1 = 0; s1 <= steps; ++s1) {
      for (int s2 = std::max(0, s1 - window); s2 <= std::min(steps, s1 + window); ++s2) {
        if ((pk[static_cast<std::size_t>(s1)] - pj[static_cast<std::size_t>(s2)]).squaredNorm() < d2max) return true;
      }
    }
    return false;
  };
  std::vector<char> rel(ne * nv, 0);
  for (std::size_t k = 0; k < ne; ++k) {
    for (std::size_t j = 0; j < nv; ++j) rel[k * nv + j] = (k != j && relevant(k, j)) ? 1 : 0;
  }

  // 5. Objects with sizes and rewards.
  SchedulingProblem& pr = out.problem;
  pr.vehicles = std::move(ids);
  for (std::size_t i = 0; i < nv; ++i) {
    for (std::size_t k = 0; k < ne; ++k) {
      const double frac = seen[i * ne + k];
      if (k == i || frac <= 0.0) continue;
      const double d = std::max(1.0, (ents[k].box.center - ents[i].box.center).norm());
      const double factor = ents[k].kind == Kind::kCar ? 1.0 : (ents[k].kind == Kind::kTruck ? 2.5 : 0.3);
      const double pts = cfg.points_ref * std::pow(cfg.points_ref_distance_m / d, 2) * factor * frac;
      const auto npts = std::clamp(static_cast<int>(std::lround(pts)), cfg.min_points, cfg.max_points);
      SchedObject obj{static_cast<int>(i), ents[k].id,
                      static_cast<std::int64_t>(npts) * cfg.bytes_per_point, {}};
      for (std::size_t j = 0; j < nv; ++j) {
        if (j == i || j == k) continue;
        const double vis = seen[j * ne + k] > 0.0 ? 1.0 : 0.0;
        const double y = (1.0 - vis) * rel[k * nv + j];
        if (y > 0.0) obj.interests.push_back(Interest{static_cast<int>(j), y});
      }
      out.relevant_objects += obj.interests.empty() ? 0 : 1;
      pr.objects.push_back(std::move(obj));
    }
  }
  out.mean_objects_per_vehicle = static_cast<double>(pr.objects.size()) / static_cast<double>(nv);
  // 7. Channel.
  pr.p.assign(nv * nv, 0.0);
  for (std::size_t i = 0; i < nv; ++i) {
    for (std::size_t j = 0; j < nv; ++j) {
      if (i == j) continue;
      const double d = (ents[i].box.center - ents[j].box.center).norm();
      pr.p[i * nv + j] = 1.0 / (1.0 + std::exp((d - cfg.p_d50_m) / cfg.p_scale_m));
    }
  }
  // 8. Frames.
  Expected<std::vector<Frame>> frames =
      make_frames(cfg.bandwidth_mbps * 1e6, Time::from_seconds(cfg.interval_ms * 1e-3), cfg.frames);
  if (!frames.ok()) return Error{std::string(what) + ": " + frames.error().message};
  pr.frames = std::move(*frames);
  if (Status st = pr.validate(); !st.ok()) return Error{std::string(what) + " produced an invalid problem: " + st.error().message};
  return out;
}

}  // namespace

Expected<double> parse_set_number(std::string_view key, std::string_view value) {
  const std::string v(value);
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || errno != 0 || !std::isfinite(x)) {
    return Error{"--set " + std::string(key) + "=" + v + ": expected a number"};
  }
  return x;
}


std::vector<std::string> generator_param_keys() {
  std::vector<std::string> keys;
  for (const Param& p : kParams) keys.emplace_back(p.key);
  return keys;
}

Status set_generator_param(IntersectionConfig& config, std::string_view key, std::string_view value) {
  for (const Param& p : kParams) {
    if (key != p.key) continue;
    AC_ASSIGN_OR_RETURN(const double x, parse_set_number(key, value));
    if (std::holds_alternative<int IntersectionConfig::*>(p.field)) {
      if (x != std::floor(x) || std::abs(x) > 1e9) {
        return Error{"--set " + std::string(key) + "=" + std::string(value) + ": expected an integer"};
      }
      config.*std::get<int IntersectionConfig::*>(p.field) = static_cast<int>(x);
    } else {
      config.*std::get<double IntersectionConfig::*>(p.field) = x;
    }
    return validate(config);
  }
  std::string known;
  for (const Param& p : kParams) known += (known.empty() ? "" : ", ") + std::string(p.key);
  return Error{"unknown generator key '" + std::string(key) + "' (expected one of: " + known + ")"};
}

Status validate(const IntersectionConfig& c) {
  auto positive = [](const char* key, double v) -> Status {
    if (!(v > 0.0)) return Error{std::string(key) + " = " + std::to_string(v) + " (expected > 0)"};
    return ok_status();
  };
  for (const auto& [key, v] : {std::pair{"domain_radius_m", c.domain_radius_m}, {"lane_width_m", c.lane_width_m},
                               {"slot_spacing_m", c.slot_spacing_m}, {"stop_line_m", c.stop_line_m},
                               {"lidar_range_m", c.lidar_range_m}, {"points_ref", c.points_ref},
                               {"points_ref_distance_m", c.points_ref_distance_m}, {"horizon_s", c.horizon_s},
                               {"conflict_distance_m", c.conflict_distance_m}, {"p_scale_m", c.p_scale_m},
                               {"bandwidth_mbps", c.bandwidth_mbps}, {"interval_ms", c.interval_ms}}) {
    AC_TRY(positive(key, v));
  }
  if (c.lanes_per_direction < 1) return Error{"lanes_per_direction = " + std::to_string(c.lanes_per_direction) + " (expected >= 1)"};
  if (c.frames < 1) return Error{"frames = " + std::to_string(c.frames) + " (expected >= 1)"};
  if (c.min_points < 1 || c.max_points < c.min_points) {
    return Error{"min_points/max_points = " + std::to_string(c.min_points) + "/" + std::to_string(c.max_points) +
                 " (expected 1 <= min_points <= max_points)"};
  }
  if (c.bytes_per_point < 1) return Error{"bytes_per_point = " + std::to_string(c.bytes_per_point) + " (expected >= 1)"};
  if (c.truck_fraction < 0.0 || c.truck_fraction > 1.0) return Error{"truck_fraction = " + std::to_string(c.truck_fraction) + " (expected in [0, 1])"};
  if (c.stopped_fraction < 0.0 || c.stopped_fraction > 1.0) return Error{"stopped_fraction = " + std::to_string(c.stopped_fraction) + " (expected in [0, 1])"};
  if (c.pedestrians_per_vehicle < 0.0) return Error{"pedestrians_per_vehicle = " + std::to_string(c.pedestrians_per_vehicle) + " (expected >= 0)"};
  if (c.conflict_window_s < 0.0) return Error{"conflict_window_s = " + std::to_string(c.conflict_window_s) + " (expected >= 0)"};
  const double road_half = c.lanes_per_direction * c.lane_width_m;
  if (c.stop_line_m <= road_half) {
    return Error{"stop_line_m = " + std::to_string(c.stop_line_m) + " (expected > lanes_per_direction * lane_width_m = " +
                 std::to_string(road_half) + ", outside the junction box)"};
  }
  return ok_status();
}

Expected<GeneratedInstance> generate_intersection(const IntersectionConfig& cfg, int vehicles, std::uint64_t seed,
                                                  std::uint64_t instance) {
  if (Status st = validate(cfg); !st.ok()) return Error{"generator: " + st.error().message};
  if (vehicles < 1) return Error{"generator: vehicles = " + std::to_string(vehicles) + " (expected >= 1)"};
  RngStream rng(seed, "scheduler.generator", instance);
  const Vec arms[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};  // E, N, W, S: outward from the centre
  const double w = cfg.lane_width_m;
  const double road_half = cfg.lanes_per_direction * w;
  const int lanes_total = 4 * 2 * cfg.lanes_per_direction;

  // 2. Slots along every inbound and outbound lane; extend the arms if the domain is too small.
  double arm_end = cfg.domain_radius_m;
  const double needed_per_lane = std::ceil(vehicles / (0.7 * lanes_total));
  arm_end = std::max(arm_end, cfg.stop_line_m + needed_per_lane * cfg.slot_spacing_m);
  struct Slot { int arm; bool inbound; int lane; double t; };
  std::vector<Slot> slots;
  for (int m = 0; m < 4; ++m) {
    for (int dir = 0; dir < 2; ++dir) {
      for (int l = 0; l < cfg.lanes_per_direction; ++l) {
        for (double t = cfg.stop_line_m; t <= arm_end + 1e-9; t += cfg.slot_spacing_m) slots.push_back({m, dir == 0, l, t});
      }
    }
  }
  for (std::size_t i = slots.size(); i > 1; --i) std::swap(slots[i - 1], slots[static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(i) - 1))]);
  const int steps = static_cast<int>(std::ceil(cfg.horizon_s / kStepS));

  GeneratedInstance out;
  std::vector<Entity> ents;
  for (int v = 0; v < vehicles; ++v) {
    const Slot& sl = slots[static_cast<std::size_t>(v)];
    Entity e;
    e.id = ObjectId{v};
    const bool truck = rng.bernoulli(cfg.truck_fraction);
    e.kind = truck ? Kind::kTruck : Kind::kCar;
    out.trucks += truck ? 1 : 0;
    const Vec a = arms[sl.arm];
    const double off = (sl.lane + 0.5) * w;
    const double t = sl.t + rng.uniform(-1.0, 1.0);
    const Vec heading = sl.inbound ? Vec(-a) : a;
    const Vec pos = t * a + off * (sl.inbound ? left_of(a) : right_of(a));
    e.box = OrientedBox2{pos, truck ? 8.5 : 4.6, truck ? 2.5 : 1.9, std::atan2(heading.y(), heading.x())};
    std::vector<Vec> poly{pos};
    double speed = rng.uniform(5.0, 13.0);
    if (sl.inbound) {
      if (rng.bernoulli(cfg.stopped_fraction)) speed = 0.0;  // waiting at the stop line or in a queue
      const double u = rng.uniform01();
      const int exit = u < 0.6 ? (sl.arm + 2) % 4 : (u < 0.8 ? (sl.arm + 3) % 4 : (sl.arm + 1) % 4);
      const Vec ax = arms[exit];
      const Vec entry = (cfg.stop_line_m - 3.0) * a + off * left_of(a);
      const Vec leave = (cfg.stop_line_m - 3.0) * ax + off * right_of(ax);
      // Bezier control point: where the inbound lane line meets the outbound lane line.
      Vec ctrl = 0.5 * (entry + leave);
      const Vec d1 = -a, d2 = ax;
      const double det = d1.x() * (-d2.y()) + d2.x() * d1.y();
      if (std::abs(det) > 1e-9) {
        const Vec r = leave - entry;
        const double s1 = (r.x() * (-d2.y()) + d2.x() * r.y()) / det;
        ctrl = entry + s1 * d1;
      }
      poly.push_back(entry);
      for (int b = 1; b <= 12; ++b) {
        const double tb = b / 12.0;
        poly.push_back((1 - tb) * (1 - tb) * entry + 2 * (1 - tb) * tb * ctrl + tb * tb * leave);
      }
      poly.push_back(leave + 300.0 * ax);
    } else {
      poly.push_back(pos + 300.0 * heading);
    }
    e.path = sample_polyline(poly, speed, steps);
    ents.push_back(std::move(e));
  }
  // 3. Pedestrians crossing an arm on its crosswalk, just outside the junction box.
  out.pedestrians = static_cast<int>(std::lround(cfg.pedestrians_per_vehicle * vehicles));
  for (int q = 0; q < out.pedestrians; ++q) {
    const Vec a = arms[rng.uniform_int(0, 3)];
    const double t = road_half + 1.5;
    const double across = rng.uniform(-road_half - 2.0, road_half + 2.0);
    const Vec pos = t * a + across * left_of(a);
    const Vec dir = rng.bernoulli(0.5) ? left_of(a) : right_of(a);
    Entity e;
    e.kind = Kind::kPedestrian;
    e.id = ObjectId{static_cast<std::int32_t>(ents.size())};
    e.box = OrientedBox2{pos, 0.6, 0.6, std::atan2(dir.y(), dir.x())};
    e.path = sample_polyline({pos, Vec(pos + 100.0 * dir)}, 1.3, steps);
    ents.push_back(std::move(e));
  }
  // 1. Corner buildings.
  std::vector<OrientedBox2> buildings;
  if (cfg.building_setback_m >= 0.0) {
    const double near = road_half + cfg.building_setback_m, size = 2.0 * arm_end;
    for (int sx : {-1, 1}) {
      for (int sy : {-1, 1}) buildings.push_back(OrientedBox2{Vec(sx * (near + size / 2), sy * (near + size / 2)), size, size, 0.0});
    }
  }

  std::vector<VehicleId> ids;
  for (int v = 0; v < vehicles; ++v) ids.push_back(VehicleId{v});
  return build_problem(cfg, ents, static_cast<std::size_t>(vehicles), buildings, std::move(ids), std::move(out), "generator");
}

Expected<GeneratedInstance> problem_from_snapshot(const WorldSnapshot& snapshot, const std::vector<OrientedBox2>& buildings,
                                                  const IntersectionConfig& cfg, const Eigen::Vector2d& rsu) {
  if (Status st = validate(cfg); !st.ok()) return Error{"snapshot problem: " + st.error().message};
  const int steps = static_cast<int>(std::ceil(cfg.horizon_s / kStepS));
  auto is_vehicle = [](VehicleClass c) { return c == VehicleClass::kCar || c == VehicleClass::kTruck || c == VehicleClass::kBus; };
  auto entity = [&](const VehicleState& v) {
    Entity e;
    e.kind = v.vclass == VehicleClass::kCar ? Kind::kCar
             : is_vehicle(v.vclass)         ? Kind::kTruck
                                            : Kind::kPedestrian;
    e.id = ObjectId{v.id.value};
    e.box = v.box();
    const Vec p = v.pose.position();
    e.path = sample_polyline({p, Vec(p + 300.0 * v.pose.forward())}, std::max(0.0, v.speed_mps), steps);
    return e;
  };
  std::vector<Entity> ents;
  std::vector<VehicleId> ids;
  GeneratedInstance out;
  for (const VehicleState& v : snapshot.vehicles) {  // the domain's vehicles first ...
    if (is_vehicle(v.vclass) && (v.pose.position() - rsu).norm() <= cfg.domain_radius_m) {
      ents.push_back(entity(v));
      ids.push_back(v.id);
      out.trucks += v.vclass == VehicleClass::kCar ? 0 : 1;
    }
  }
  const std::size_t nv = ents.size();
  if (nv == 0) {
    return Error{"snapshot problem: no car, truck or bus within domain_radius_m = " + std::to_string(cfg.domain_radius_m) +
                 " m of the RSU at time " + std::to_string(snapshot.time.seconds()) + " s"};
  }
  for (const VehicleState& v : snapshot.vehicles) {  // ... then everything else as objects only
    if (is_vehicle(v.vclass) && (v.pose.position() - rsu).norm() <= cfg.domain_radius_m) continue;
    ents.push_back(entity(v));
    out.pedestrians += is_vehicle(v.vclass) ? 0 : 1;
  }
  return build_problem(cfg, ents, nv, buildings, std::move(ids), std::move(out), "snapshot problem");
}

}  // namespace autocast::scheduler
