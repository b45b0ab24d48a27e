#include "sim/sumo_traffic.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <set>

#include <libsumo/libsumo.h>

#include "sim/core/check.h"

namespace autocast::sim {
namespace {

bool g_running = false;  // libsumo is a process-wide singleton: at most one simulation per process

// SUMO angle: degrees clockwise from north. Ours: radians counter-clockwise from east.
double heading_from_sumo(double angle_deg) { return wrap_angle((90.0 - angle_deg) * kPi / 180.0); }
double sumo_angle(double heading_rad) {
  double a = 90.0 - heading_rad * 180.0 / kPi;
  a = std::fmod(a, 360.0);
  return a < 0 ? a + 360.0 : a;
}

// libsumo's exception texts may span lines ("The edge 'x' ... is not known.\n The route can not be
// build."): one line, each line break and the indent after it one space.
std::string one_line(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\n' && text[i] != '\r') {
      out += text[i];
      continue;
    }
    while (i + 1 < text.size() && (text[i + 1] == ' ' || text[i + 1] == '\n' || text[i + 1] == '\r' || text[i + 1] == '\t')) ++i;
    if (i + 1 < text.size() && !out.empty()) out += ' ';
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

template <class F>
Status guarded(const std::string& what, F&& f) {
  try {
    f();
  } catch (const libsumo::TraCIException& e) {
    return Error{"SUMO: " + what + ": " + one_line(e.what())};
  } catch (const std::exception& e) {
    return Error{"SUMO: " + what + ": " + one_line(e.what())};
  }
  return ok_status();
}

// SUMO prints why it cannot load a configuration to stderr, over several lines ("Error: expected end of
// tag 'poly'" / " In file '...'" / " At line/column 5/3."), and libsumo then throws a bare "Process
// Error". While SUMO starts, fd 2 goes to a temporary file, so a failure can be one line with SUMO's
// words; on success whatever SUMO printed is passed on unchanged.
class StderrCapture {
 public:
  StderrCapture() {
    std::fflush(stderr);
    std::cerr.flush();
    file_ = std::tmpfile();
    if (file_) saved_ = ::dup(2);
    if (saved_ >= 0 && ::dup2(::fileno(file_), 2) < 0) {
      ::close(saved_);
      saved_ = -1;
    }
  }
  ~StderrCapture() {
    restore();
    if (file_) std::fclose(file_);
  }
  StderrCapture(const StderrCapture&) = delete;
  StderrCapture& operator=(const StderrCapture&) = delete;

  // Restores stderr and returns what was written to it meanwhile.
  std::string finish() {
    restore();
    std::string text;
    if (!file_) return text;
    std::rewind(file_);
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, file_)) > 0;) text.append(buf, n);
    return text;
  }

 private:
  void restore() {
    if (saved_ < 0) return;
    std::fflush(stderr);
    std::cerr.flush();
    ::dup2(saved_, 2);
    ::close(saved_);
    saved_ = -1;
  }
  std::FILE* file_ = nullptr;
  int saved_ = -1;
};

// SUMO's "Error: ..." messages (each with its indented continuation lines) as one line.

// A polygon's `height` (metres: "12", "12.5", "12 m" as OSM writes it) or `building:levels` value.
std::optional<double> metres(std::string v, bool allow_unit) {
  while (!v.empty() && v.back() == ' ') v.pop_back();
  if (allow_unit && v.size() > 1 && v.back() == 'm') {
    v.pop_back();
    while (!v.empty() && v.back() == ' ') v.pop_back();
  }
  std::size_t lead = 0;
  while (lead < v.size() && v[lead] == ' ') ++lead;
  double x = 0;
  const char* first = v.data() + lead;
  const char* last = v.data() + v.size();
  auto [end, ec] = std::from_chars(first, last, x);
  if (first == last || ec != std::errc() || end != last || !std::isfinite(x) || x < 0) return std::nullopt;
  return x;
}

bool is_building_type(const std::string& type, const std::vector<std::string>& prefixes) {
  for (const auto& p : prefixes)
    if (type.rfind(p, 0) == 0) return true;
  return false;
}

double ring_area(const std::vector<Eigen::Vector2d>& ring) {
  double a = 0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const auto& p = ring[i];
    const auto& q = ring[(i + 1) % ring.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return a / 2.0;
}

// A polygon read through libsumo as a Building, or nothing when it is not an occluder (its type, an open
// line, fewer than 3 distinct points, no area, 0 m tall).
Expected<std::optional<Building>> building_of(const std::string& id, const BuildingRules& rules, const std::string& where) {
  if (!is_building_type(libsumo::Polygon::getType(id), rules.types)) return std::optional<Building>{};
  const auto shape = libsumo::Polygon::getShape(id).value;
  std::vector<Eigen::Vector2d> ring;
  for (const auto& p : shape)
    if (ring.empty() || (Eigen::Vector2d(p.x, p.y) - ring.back()).norm() > 1e-6) ring.emplace_back(p.x, p.y);
  // An outline (fill="0") is a building when it closes on itself; a filled polygon is closed by SUMO.
  const bool closed = ring.size() > 1 && (ring.front() - ring.back()).norm() <= 1e-6;
  if (!libsumo::Polygon::getFilled(id) && !closed) return std::optional<Building>{};
  if (closed) ring.pop_back();
  if (ring.size() < 3 || std::abs(ring_area(ring)) < 1e-6) return std::optional<Building>{};
  Building b;
  b.id = id;
  b.footprint = std::move(ring);
  const std::string height = libsumo::Polygon::getParameter(id, "height");
  const std::string levels = libsumo::Polygon::getParameter(id, "building:levels");
  if (!height.empty()) {
    const auto h = metres(height, true);
    if (!h) return Error{where + ": polygon '" + id + "': height = '" + height + "': expected metres >= 0 (e.g. 12 or 12 m)"};
    b.height_m = *h;
  } else if (!levels.empty()) {
    const auto n = metres(levels, false);
    if (!n) return Error{where + ": polygon '" + id + "': building:levels = '" + levels + "': expected a number >= 0"};
    b.height_m = *n * rules.level_height_m;
  } else {
    b.height_m = rules.default_height_m;
  }
  if (b.height_m <= 0) return std::optional<Building>{};
  return std::optional<Building>{std::move(b)};
}

}  // namespace

std::string fold_sumo_errors(const std::string& text) {
  // SUMO: "Error: <what>" then, for XML, " In file '<f>'" and " At line/column <l>/<c>." on lines of
  // their own. Folded: "<what> (<f>, line <l>, column <c>)".
  std::vector<std::string> errors;
  std::string file, line_col;
  const auto close_error = [&] {
    if (errors.empty() || (file.empty() && line_col.empty())) return;
    std::string where = file;
    if (!line_col.empty()) {
      const auto slash = line_col.find('/');
      const std::string pos = slash == std::string::npos ? "at " + line_col
                                                         : "line " + line_col.substr(0, slash) + ", column " + line_col.substr(slash + 1);
      where += (where.empty() ? "" : ", ") + pos;
    }
    errors.back() += " (" + where + ")";
    file.clear();
    line_col.clear();
  };
  bool in_error = false;
  std::size_t from = 0;
  while (from < text.size()) {
    std::size_t to = text.find('\n', from);
    if (to == std::string::npos) to = text.size();
    std::string line = text.substr(from, to - from);
    from = to + 1;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    std::size_t lead = 0;
    while (lead < line.size() && line[lead] == ' ') ++lead;
    const std::string body = line.substr(lead);
    if (line.rfind("Error: ", 0) == 0) {
      close_error();
      errors.push_back(line.substr(7));
      in_error = true;
    } else if (in_error && lead > 0 && body.rfind("In file '", 0) == 0 && body.size() > 10) {
      file = body.substr(9, body.size() - 10);
    } else if (in_error && lead > 0 && body.rfind("At line/column ", 0) == 0) {
      line_col = body.substr(15);
      if (!line_col.empty() && line_col.back() == '.') line_col.pop_back();
    } else if (in_error && lead > 0 && !body.empty()) {
      errors.back() += " " + body;
    } else {
      close_error();
      in_error = false;
    }
  }
  close_error();
  std::string out;
  for (const auto& e : errors) out += (out.empty() ? "" : "; ") + e;
  return out;
}

Expected<std::unique_ptr<SumoTraffic>> SumoTraffic::start(const SumoOptions& o) {
  if (g_running) return Error{"SUMO: a simulation is already running in this process (libsumo allows one)"};
  if (o.step.ns <= 0) return Error{"SUMO: step must be > 0"};
  if (!std::getenv("SUMO_HOME")) setenv("SUMO_HOME", "/usr/share/sumo", 0);  // silences SUMO's warning
  std::vector<std::string> args = {"sumo"};
  if (!o.sumocfg.empty()) {
    if (!std::filesystem::exists(o.sumocfg)) return Error{o.sumocfg.string() + ": SUMO configuration not found"};
    args.insert(args.end(), {"-c", o.sumocfg.string()});
  } else {
    if (!std::filesystem::exists(o.net_file)) return Error{o.net_file.string() + ": SUMO network not found"};
    args.insert(args.end(), {"-n", o.net_file.string()});
  }
  args.insert(args.end(), {"--step-length", std::to_string(o.step.seconds()), "--seed", std::to_string(o.seed),
                           "--collision.action", "none", "--no-step-log", "true", "--no-warnings", "true",
                           "--duration-log.disable", "true", "--begin", "0"});
  args.insert(args.end(), o.extra_args.begin(), o.extra_args.end());
  std::unique_ptr<SumoTraffic> t(new SumoTraffic());
  t->step_ = o.step;
  t->source_ = o.sumocfg.empty() ? o.net_file.string() : o.sumocfg.string();
  StderrCapture capture;
  Status st = guarded("start", [&] { libsumo::Simulation::start(args); });
  const std::string printed = capture.finish();
  if (!st) {
    const std::string why = fold_sumo_errors(printed);
    return Error{"SUMO cannot load " + t->source_ + ": " + (why.empty() ? st.error().message : why)};
  }
  std::cerr << printed << std::flush;
  g_running = true;
  return t;
}

SumoTraffic::~SumoTraffic() {
  if (!g_running) return;
  try {
    libsumo::Simulation::close();
  } catch (...) {
  }
  g_running = false;
}

Expected<RoadNetwork> SumoTraffic::read_network(const BuildingRules& rules) const {
  RoadNetwork net;
  std::optional<Error> bad;
  Status st = guarded("reading the network", [&] {
    for (const auto& id : libsumo::Lane::getIDList()) {
      Lane l;
      l.id = id;
      l.edge = libsumo::Lane::getEdgeID(id);
      l.internal = !id.empty() && id[0] == ':';
      const auto us = id.rfind('_');
      l.index = us == std::string::npos ? 0 : std::atoi(id.c_str() + us + 1);
      for (const auto& p : libsumo::Lane::getShape(id).value)
        l.shape.emplace_back(p.x, p.y, p.z == libsumo::INVALID_DOUBLE_VALUE ? 0.0 : p.z);
      l.width_m = libsumo::Lane::getWidth(id);
      l.speed_limit_mps = libsumo::Lane::getMaxSpeed(id);
      const auto allowed = libsumo::Lane::getAllowed(id);
      l.allows_cars = allowed.empty() || std::find(allowed.begin(), allowed.end(), "passenger") != allowed.end();
      for (const auto& c : libsumo::Lane::getLinks(id)) l.links.push_back({c.approachedLane, c.approachedInternal});
      net.lanes.push_back(std::move(l));
    }
    std::set<std::string> signalled;
    for (const auto& tls : libsumo::TrafficLight::getIDList())
      for (const auto& j : libsumo::TrafficLight::getControlledJunctions(tls)) signalled.insert(j);
    for (const auto& id : libsumo::Junction::getIDList()) {
      Junction j;
      j.traffic_light = signalled.contains(id);
      j.id = id;
      const auto pos = libsumo::Junction::getPosition(id);
      j.center = {pos.x, pos.y};
      for (const auto& p : libsumo::Junction::getShape(id).value) j.outline.emplace_back(p.x, p.y);
      net.junctions.push_back(std::move(j));
    }
    for (const auto& id : libsumo::Polygon::getIDList()) {
      auto b = building_of(id, rules, source_);
      if (!b) {
        bad = b.error();
        return;
      }
      if (*b) net.buildings.push_back(std::move(**b));
    }
    const auto bounds = libsumo::Simulation::getNetBoundary().value;
    if (bounds.size() == 2) {
      net.min_xy = {bounds[0].x, bounds[0].y};
      net.max_xy = {bounds[1].x, bounds[1].y};
    }
  });
  if (!st) return st.error();
  if (bad) return *bad;
  std::sort(net.lanes.begin(), net.lanes.end(), [](const Lane& a, const Lane& b) { return a.id < b.id; });
  std::sort(net.buildings.begin(), net.buildings.end(), [](const Building& a, const Building& b) { return a.id < b.id; });
  return net;
}

Status SumoTraffic::add_vtype(const std::string& id, const VTypeDims& d) {
  vtypes_[id] = d;
  return guarded("adding vType " + id, [&] {
    libsumo::VehicleType::copy("DEFAULT_VEHTYPE", id);
    libsumo::VehicleType::setVehicleClass(id, d.sumo_vclass);
    libsumo::VehicleType::setLength(id, d.length_m);
    libsumo::VehicleType::setWidth(id, d.width_m);
    libsumo::VehicleType::setHeight(id, d.height_m);
    libsumo::VehicleType::setMinGap(id, d.min_gap_m);
  });
}

VehicleId SumoTraffic::id_for(const std::string& name) {
  auto [it, inserted] = ids_.try_emplace(name, VehicleId{next_id_});
  if (inserted) ++next_id_;
  return it->second;
}

Status SumoTraffic::add_actor(const std::string& name, Role role, const std::string& vtype,
                              const std::vector<std::string>& edges) {
  if (!vtypes_.contains(vtype)) return Error{"actor " + name + ": unknown vType " + vtype};
  const std::string route = "route_" + std::to_string(route_counter_++);
  Status st = guarded("adding actor " + name, [&] {
    libsumo::Route::add(route, edges);
    libsumo::Vehicle::add(name, route, vtype, "now", "best", "base", "0");
    libsumo::Vehicle::setSpeedMode(name, 0);        // no safety checks: we decide its motion
    libsumo::Vehicle::setLaneChangeMode(name, 0);
  });
  if (!st) return st;
  actors_[name] = Actor{id_for(name), role, vtype, {}, 0.0, false, false};
  return ok_status();
}

Status SumoTraffic::add_background(const std::string& name, const std::string& vtype, const std::vector<std::string>& edges,
                                   const std::string& depart_pos) {
  if (!vtypes_.contains(vtype)) return Error{"background " + name + ": unknown vType " + vtype};
  const std::string route = "route_" + std::to_string(route_counter_++);
  return guarded("adding background vehicle " + name, [&] {
    libsumo::Route::add(route, edges);
    libsumo::Vehicle::add(name, route, vtype, "now", "best", depart_pos, "max");
  });
}

void SumoTraffic::place_actor(const std::string& name, const Pose2& center, double speed_mps) {
  auto it = actors_.find(name);
  AC_CHECK_MSG(it != actors_.end(), "unknown actor " + name);
  it->second.pose = center;
  it->second.speed_mps = speed_mps;
  it->second.placed = true;
}

Status SumoTraffic::remove_actor(const std::string& name) {
  auto it = actors_.find(name);
  if (it == actors_.end() || it->second.removed) return ok_status();
  it->second.removed = true;
  return guarded("removing " + name, [&] { libsumo::Vehicle::unsubscribe(name);
    libsumo::Vehicle::remove(name, libsumo::REMOVE_ARRIVED);
  });
}

void SumoTraffic::reserve(const std::string& name, Role role) {
  AC_CHECK_MSG(world_.time.ns == 0, "reserve " + name + " before the first step");
  id_for(name);
  reserved_[name] = role;
}

Expected<SumoTraffic::Route> SumoTraffic::take_over(const std::string& name) {
  const auto r = reserved_.find(name);
  AC_CHECK_MSG(r != reserved_.end(), "take_over: " + name + " was not reserved");
  const auto it = std::find_if(world_.vehicles.begin(), world_.vehicles.end(), [&](const VehicleState& v) { return v.name == name; });
  if (it == world_.vehicles.end()) return Error{"SUMO: take_over: " + name + " is not in the network"};
  Route route;
  Status st = guarded("taking over " + name, [&] {
    route.lane = libsumo::Vehicle::getLaneID(name);
    const auto edges = libsumo::Vehicle::getRoute(name);
    const int at = std::max(0, libsumo::Vehicle::getRouteIndex(name));
    route.edges.assign(edges.begin() + std::min<std::ptrdiff_t>(at, static_cast<std::ptrdiff_t>(edges.size())), edges.end());
    route.max_speed_mps = libsumo::VehicleType::getMaxSpeed(it->vtype);
    libsumo::Vehicle::setSpeedMode(name, 0);  // no safety checks: the planner decides its motion
    libsumo::Vehicle::setLaneChangeMode(name, 0);
  });
  if (!st) return st.error();
  Actor a{it->id, r->second, it->vtype, it->pose, it->speed_mps, true, false};
  a.keep_route = 1;
  actors_[name] = a;
  return route;
}

Status SumoTraffic::step() {
  // Actors first: SUMO's position is the front bumper, ours the body centre.
  for (auto& [name, a] : actors_) {
    if (a.removed || !a.placed) continue;
    const double half = vtypes_[a.vtype].length_m / 2.0;
    const Eigen::Vector2d front = a.pose.position() + half * a.pose.forward();
    Status st = guarded("moving " + name + " at t=" + std::to_string(world_.time.seconds()), [&] {
      libsumo::Vehicle::moveToXY(name, "", -1, front.x(), front.y(), sumo_angle(a.pose.heading_rad), a.keep_route);
      libsumo::Vehicle::setSpeed(name, a.speed_mps);
    });
    if (!st) return st;
  }
  Status st = guarded("step at t=" + std::to_string(world_.time.seconds()), [&] { libsumo::Simulation::step(); });
  if (!st) return st;
  return read_world();
}

Status SumoTraffic::read_world() {
  return guarded("reading vehicles", [&] {
    world_.time = world_.time + step_;
    auto& vs = world_.vehicles;
    bool reorder = false;
    // Departures: static fields (id, type, size) are read once per vehicle, not every step.
    for (const auto& name : libsumo::Simulation::getDepartedIDList()) {
      if (actors_.contains(name)) continue;
      VehicleState v;
      v.name = name;
      v.id = id_for(name);
      if (const auto r = reserved_.find(name); r != reserved_.end()) v.role = r->second;
      v.vtype = libsumo::Vehicle::getTypeID(name);
      auto dims_it = vtypes_.find(v.vtype);
      if (dims_it == vtypes_.end()) {
        // A vType of the user's own files: read its dimensions once.
        VTypeDims d;
        d.sumo_vclass = libsumo::VehicleType::getVehicleClass(v.vtype);
        d.length_m = libsumo::VehicleType::getLength(v.vtype);
        d.width_m = libsumo::VehicleType::getWidth(v.vtype);
        d.height_m = libsumo::VehicleType::getHeight(v.vtype);
        dims_it = vtypes_.emplace(v.vtype, d).first;
      }
      const VTypeDims& d = dims_it->second;
      v.vclass = vehicle_class_from_sumo(d.sumo_vclass);
      v.sumo_vclass = d.sumo_vclass;
      v.length_m = d.length_m;
      v.width_m = d.width_m;
      v.height_m = d.height_m;
      reorder = reorder || (!vs.empty() && v.id < vs.back().id);  // a reserved vehicle's id is older than its departure
      vs.push_back(std::move(v));  // new ids are the largest so far: the vector stays ordered by id
    }
    const auto arrived = libsumo::Simulation::getArrivedIDList();
    if (!arrived.empty()) {
      const std::set<std::string> gone(arrived.begin(), arrived.end());
      std::erase_if(vs, [&](const VehicleState& v) { return gone.contains(v.name); });
      for (auto& [name, a] : actors_)
        if (gone.contains(name)) a.removed = true;  // a taken-over vehicle SUMO let arrive at its route's end
    }
    for (const auto& [name, a] : actors_) {
      auto it = std::find_if(vs.begin(), vs.end(), [&](const VehicleState& v) { return v.id == a.id; });
      if (!a.placed || a.removed) {
        if (it != vs.end()) vs.erase(it);
        continue;
      }
      if (it == vs.end()) {
        // Actors are in the snapshot from the moment we place them, whether SUMO inserted them yet or not.
        const VTypeDims& d = vtypes_.at(a.vtype);
        VehicleState v;
        v.id = a.id;
        v.name = name;
        v.role = a.role;
        v.vtype = a.vtype;
        v.vclass = vehicle_class_from_sumo(d.sumo_vclass);
        v.length_m = d.length_m;
        v.width_m = d.width_m;
        v.height_m = d.height_m;
        vs.push_back(std::move(v));
        it = vs.end() - 1;
        reorder = true;
      }
      // Actors are where we put them, not where SUMO maps them onto a lane.
      it->pose = a.pose;
      it->speed_mps = a.speed_mps;
    }
    if (reorder)
      std::sort(vs.begin(), vs.end(), [](const VehicleState& a, const VehicleState& b) { return a.id < b.id; });
    // Per step, three getters per SUMO-driven vehicle: measured cheaper than copying the subscription
    // result maps (tools/bench/traffic).
    for (auto& v : vs) {
      if (actors_.contains(v.name)) continue;  // ours; SUMO drives the rest (a reserved vehicle until take_over)
      const auto pos = libsumo::Vehicle::getPosition3D(v.name);
      const double h = heading_from_sumo(libsumo::Vehicle::getAngle(v.name));
      v.pose = {pos.x - std::cos(h) * v.length_m / 2, pos.y - std::sin(h) * v.length_m / 2, h};
      v.z_m = pos.z;
      v.speed_mps = libsumo::Vehicle::getSpeed(v.name);
    }
  });
}

}  // namespace autocast::sim
