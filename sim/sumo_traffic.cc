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
#include "sim/sumo_guard.h"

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
      std::string what = line.substr(7);
      while (!what.empty() && what.front() == ' ') what.erase(0, 1);
      // The configuration parser puts the place on an error line of its own: "Error:  (At line/column 6/15)."
      if (!errors.empty() && what.rfind("(At line/column ", 0) == 0) {
        line_col = what.substr(16, what.find(')') == std::string::npos ? std::string::npos : what.find(')') - 16);
        continue;
      }
      close_error();
      errors.push_back(what);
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

Status SumoTraffic::add_sumo_actor(const std::string& name, const std::string& vtype, const std::vector<std::string>& edges) {
  const std::string route = "route_" + std::to_string(route_counter_++);
  return guarded("adding actor " + name, [&] {
    libsumo::Route::add(route, edges);
    libsumo::Vehicle::add(name, route, vtype, "now", "best", "base", "0");
    libsumo::Vehicle::setSpeedMode(name, 0);        // no safety checks: we decide its motion
    libsumo::Vehicle::setLaneChangeMode(name, 0);
  });
}

Status SumoTraffic::add_actor(const std::string& name, Role role, const std::string& vtype,
                              const std::vector<std::string>& edges, bool later) {
  if (!vtypes_.contains(vtype)) return Error{"actor " + name + ": unknown vType " + vtype};
  if (!later) AC_TRY(add_sumo_actor(name, vtype, edges));
  actors_[name] = Actor{id_for(name), role, vtype, {}, 0.0, false, false};
  if (later) actors_[name].later_edges = edges;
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
    if (!a.later_edges.empty()) {  // entering now
      AC_TRY(add_sumo_actor(name, a.vtype, a.later_edges));
      a.later_edges.clear();
    }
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
