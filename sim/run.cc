#include "sim/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "results/fingerprint.h"
#include "scenarios/sumo_files.h"
#include "sim/actor_plan.h"
#include "sim/cooperation.h"
#include "sim/core/build_info.h"
#include "sim/core/digest.h"
#include "sim/core/rng.h"
#include "sim/sumo_traffic.h"

#ifndef AUTOCAST_VERSION
#define AUTOCAST_VERSION "0.0.0"
#endif

namespace autocast::sim {

std::string program_version() { return AUTOCAST_VERSION; }

std::string run_id(const scenarios::Scenario& sc) {
  // What was simulated: the scenario (a built-in by name; a user's .sumocfg by content alone, so the
  // same files in another folder are the same run), the resolved parameters and every input's digest.
  std::string key = (sc.sumocfg.empty() ? sc.name : std::string("sumocfg")) + "\n" + sc.params.to_json();
  for (const InputFile& f : sc.inputs) key += "\n" + f.role + " " + f.digest;
  return digest_hex(key);
}

results::RunExtras run_extras(const scenarios::Scenario& sc, const RunOutput& out) {
  results::RunExtras extras{out.equipped, out.rsus, std::nullopt};
  if (!sc.sumocfg.empty())
    if (auto loc = scenarios::read_net_location(sc.sumocfg_net))
      extras.geo = results::GeoReference{loc->proj, loc->offset_x_m, loc->offset_y_m};
  return extras;
}

results::RunRecord run_record(const scenarios::Scenario& sc) {
  results::RunRecord rec;
  rec.run_id = run_id(sc);
  rec.scenario = sc.name;
  rec.mode = scenarios::mode_name(sc.config.mode);
  rec.params_json = sc.params.to_json();
  rec.seed = sc.config.run.seed;
  rec.program_version = program_version();
  rec.build = build_source();
  rec.inputs = sc.inputs;
  return rec;
}

namespace {

results::MetricsParams metrics_params(const scenarios::OutcomeConfig& o) {
  results::MetricsParams mp;
  mp.classify = {o.near_miss_m, o.ttc_s, o.pet_s};
  mp.deadlock_after_s = o.deadlock_s;
  mp.block_ahead_m = o.block_ahead_m;
  return mp;
}

BuildingRules building_rules(const scenarios::BuildingConfig& b) { return {b.types, b.default_height_m, b.level_height_m}; }

// SUMO started and the network read: a failure here is the inputs' (*input_error).
Expected<std::unique_ptr<SumoTraffic>> load_traffic(const SumoOptions& opt, const scenarios::BuildingConfig& buildings,
                                                    RoadNetwork& net, bool* input_error, RunProgress* progress) {
  if (progress) progress->set(RunPhase::kLoadingSumo);
  auto traffic = SumoTraffic::start(opt);
  if (traffic) {
    auto read = (*traffic)->read_network(building_rules(buildings));
    if (read) {
      net = std::move(*read);
      if (progress) progress->set(RunPhase::kSettingUp);
      return traffic;
    }
    traffic = read.error();
  }
  if (input_error) *input_error = true;
  return traffic.error();
}

Expected<RunOutput> run_sumocfg(const scenarios::Scenario& sc, RunOutput out, bool* input_error, RunProgress* progress) {
  SumoOptions opt;
  opt.sumocfg = sc.sumocfg;
  opt.step = sc.config.run.traffic_step;
  opt.seed = sc.config.run.seed;
  RoadNetwork net;
  auto traffic = load_traffic(opt, sc.config.buildings, net, input_error, progress);
  if (!traffic) return traffic.error();
  if (progress) progress->set(RunPhase::kRunning);
  const Time end = sc.config.run.timeout;
  results::MetricsParams mp = metrics_params(sc.config.outcome);
  mp.series_all_vehicles = true;
  results::Metrics metrics(mp);
  std::set<std::string> seen;
  while ((*traffic)->now() < end) {
    if (auto st = (*traffic)->step(); !st) return st.error();
    if (progress) progress->sim_ns.store((*traffic)->now().ns, std::memory_order_relaxed);
    const auto& w = (*traffic)->world();
    metrics.observe(w);
    out.max_vehicles = std::max(out.max_vehicles, static_cast<int>(w.vehicles.size()));
    for (const auto& v : w.vehicles) seen.insert(v.name);
    ++out.traffic_steps;
  }
  out.departed = static_cast<int>(seen.size());
  out.result = metrics.result(/*ego_cleared=*/false);  // no ego to get through: never "safe"
  out.series = metrics.series();
  out.result.fingerprint = results::fingerprint(out.series, {});
  out.record.sim_s = (*traffic)->now().seconds();
  return out;
}

}  // namespace

namespace {

// The opening tags <vehicle ...>, <trip ...> and <flow ...> of a SUMO route file (outside comments),
// as the text up to their '>'.
std::vector<std::pair<std::string, std::string>> demand_elements(const std::string& xml) {
  std::vector<std::pair<std::string, std::string>> out;
  for (std::size_t at = 0; (at = xml.find('<', at)) != std::string::npos;) {
    if (xml.compare(at, 4, "<!--") == 0) {
      const std::size_t end = xml.find("-->", at);
      at = end == std::string::npos ? xml.size() : end + 3;
      continue;
    }
    const std::size_t end = std::min(xml.find('>', at), xml.size());
    for (const char* tag : {"vehicle", "trip", "flow"}) {
      const std::size_t n = std::char_traits<char>::length(tag);
      if (xml.compare(at + 1, n, tag) != 0 || at + 1 + n >= xml.size()) continue;
      const char next = xml[at + 1 + n];
      if (next == ' ' || next == '\t' || next == '\n' || next == '\r') out.emplace_back(tag, xml.substr(at, end - at));
    }
    at = end;
  }
  return out;
}

std::optional<std::string> xml_attribute(const std::string& elem, const std::string& name) {
  for (const char q : {'"', '\''}) {
    for (std::size_t at = 0; (at = elem.find(name + "=" + q, at)) != std::string::npos; at += name.size()) {
      const char before = at == 0 ? ' ' : elem[at - 1];
      if (before != ' ' && before != '\t' && before != '\n' && before != '\r') continue;
      const std::size_t from = at + name.size() + 2;
      const std::size_t to = elem.find(q, from);
      if (to != std::string::npos) return elem.substr(from, to - from);
    }
  }
  return std::nullopt;
}

std::optional<double> number(const std::optional<std::string>& text) {
  if (!text || text->empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text->c_str(), &end);
  if (end != text->c_str() + text->size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

Status check_sumocfg_ego(const scenarios::Scenario& sc) {
  const std::string& ego = sc.config.equip.ego;
  if (ego.empty()) return ok_status();
  if (sc.sumocfg.empty())
    return Error{"--set ego = " + ego + ": only for --sumocfg runs (scenario " + sc.name + " has its own ego)"};
  const std::string where = "--set ego = " + ego + " (" + sc.sumocfg.string() + ")";
  if (sc.config.mode == scenarios::Mode::kNone)
    return Error{where + ": mode none senses and plans nothing; use --set mode=single, autocast or oracle"};
  AC_ASSIGN_OR_RETURN(const scenarios::SumoConfigFiles files, scenarios::read_sumocfg(sc.sumocfg));
  std::vector<std::filesystem::path> demand = files.routes;
  demand.insert(demand.end(), files.additionals.begin(), files.additionals.end());
  const double timeout_s = sc.config.run.timeout.seconds();
  const auto too_late = [&](double depart_s, const std::string& how) -> Status {
    if (depart_s <= timeout_s) return ok_status();
    return Error{where + ": departs at " + std::to_string(depart_s) + " s (" + how + "), after timeout_s = " +
                 std::to_string(timeout_s) + ": it would never be driven"};
  };
  for (const auto& file : demand) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return Error{file.string() + ": cannot read the route file"};
    std::ostringstream text;
    text << in.rdbuf();
    for (const auto& [tag, elem] : demand_elements(text.str())) {
      const std::optional<std::string> id = xml_attribute(elem, "id");
      if (!id) continue;
      if (tag != "flow") {
        if (*id != ego) continue;
        // depart="triggered" or similar: only the run can tell.
        if (const auto d = number(xml_attribute(elem, "depart"))) return too_late(*d, "its depart in " + file.filename().string());
        return ok_status();
      }
      // Flow FLOW's vehicles are FLOW.0, FLOW.1, ... (SUMO's naming), the n-th at begin + n periods.
      if (ego.size() <= id->size() + 1 || ego.compare(0, id->size(), *id) != 0 || ego[id->size()] != '.') continue;
      const std::string tail = ego.substr(id->size() + 1);
      if (tail.find_first_not_of("0123456789") != std::string::npos) continue;
      const double n = std::strtod(tail.c_str(), nullptr);
      const double begin = number(xml_attribute(elem, "begin")).value_or(0.0);
      const std::optional<double> end = number(xml_attribute(elem, "end"));
      const std::optional<double> count = number(xml_attribute(elem, "number"));
      std::optional<double> period = number(xml_attribute(elem, "period"));
      if (!period)
        if (const auto vph = number(xml_attribute(elem, "vehsPerHour")); vph && *vph > 0) period = 3600.0 / *vph;
      if (!period && count && end && *count > 0) period = (*end - begin) / *count;
      if (count && n >= *count)
        return Error{where + ": flow " + *id + " in " + file.filename().string() + " has only " + std::to_string(static_cast<long long>(*count)) + " vehicles"};
      if (!period) return ok_status();  // a random flow (probability, exp period): only the run can tell
      const double depart = begin + n * *period;
      if (end && depart >= *end)
        return Error{where + ": flow " + *id + " in " + file.filename().string() + " ends at " + std::to_string(*end) + " s, before its vehicle " + tail};
      return too_late(depart, "flow " + *id + ": begin + " + tail + " x " + std::to_string(*period) + " s");
    }
  }
  return Error{where + ": no vehicle, trip or flow of the route files defines it"};
}

namespace {
double wall_now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

ScenarioRun::~ScenarioRun() = default;

const WorldSnapshot& ScenarioRun::world() const { return traffic_->world(); }

CooperationFrame ScenarioRun::frame() const { return coop_ ? coop_->frame() : CooperationFrame{}; }

Expected<std::unique_ptr<ScenarioRun>> ScenarioRun::start(const scenarios::Scenario& sc,
                                                         std::vector<std::string> extra_sumo_args, bool* input_error,
                                                         RunProgress* progress) {
  if (auto st = check_sumocfg_ego(sc); !st) {
    if (input_error) *input_error = true;
    return st.error();
  }
  std::unique_ptr<ScenarioRun> r(new ScenarioRun());
  r->wall_start_s_ = wall_now_s();
  r->progress_ = progress;
  r->sc_ = sc;
  const scenarios::RunConfig& c = sc.config;
  RunOutput& out = r->out_;
  out.record = run_record(sc);

  SumoOptions opt;
  if (sc.sumocfg.empty()) {
    AC_ASSIGN_OR_RETURN(opt.net_file, scenarios::build_network(sc.network_prefix));
  } else {
    opt.sumocfg = sc.sumocfg;  // a user's configuration: SUMO drives everyone, no scenario actors
  }
  opt.step = c.run.traffic_step;
  opt.seed = c.run.seed;
  opt.extra_args = std::move(extra_sumo_args);
  AC_ASSIGN_OR_RETURN(r->traffic_, load_traffic(opt, c.buildings, r->network_, input_error, progress));
  SumoTraffic& traffic = *r->traffic_;
  if (sc.sumocfg.empty()) {
    AC_ASSIGN_OR_RETURN(r->plan_, plan_scenario(sc, r->network_));
  }

  for (const auto& vt : sc.vtypes)
    AC_TRY(traffic.add_vtype(vt.id, {vt.sumo_vclass, vt.length_m, vt.width_m, vt.height_m, c.background.min_gap_m}));
  for (const auto& a : r->plan_.actors) {
    AC_TRY(traffic.add_actor(a.id, a.role, a.vtype, a.edges));
    traffic.place_actor(a.id, a.path.pose_at(a.start_s_m), a.speed_mps);
  }
  // --set ego: a vehicle of the user's routes, actor 0 from the start (VehicleId 0, the fleet's slot
  // 0, always equipped); its route and planner come when it departs (take_over_ego).
  if (!sc.sumocfg.empty() && !c.equip.ego.empty()) {
    traffic.reserve(c.equip.ego, Role::kEgo);
    ActorPlan ego;
    ego.id = c.equip.ego;
    ego.role = Role::kEgo;
    r->plan_.actors.push_back(std::move(ego));
    r->sumo_ego_ = true;
  }
  // Background stream: Poisson arrivals from our own stream (SUMO's flows would draw from SUMO's RNG).
  if (c.background.enabled && c.background.count == 0 && !sc.background.edges.empty()) {
    r->background_rng_.emplace(c.run.seed, "background");
    r->background_rate_per_s_ = c.background.veh_per_h / 3600.0;
    if (r->background_rate_per_s_ > 0) r->next_background_s_ = r->background_rng_->exponential(r->background_rate_per_s_);
  }
  results::MetricsParams mp = metrics_params(c.outcome);
  mp.series_all_vehicles = !sc.sumocfg.empty();  // no actors: the series is everyone's (GeoJSON export)
  mp.ego_vs_all = r->sumo_ego_;                  // no collider: the ego against everyone
  r->metrics_ = std::make_unique<results::Metrics>(mp);
  r->step_ = opt.step;
  r->end_ = c.run.timeout;
  r->done_.assign(r->plan_.actors.size(), false);
  if (c.mode != scenarios::Mode::kNone) {
    AC_ASSIGN_OR_RETURN(r->coop_, Cooperation::create(sc, r->network_, r->plan_));
  }
  ScenarioRun* self = r.get();
  r->queue_.schedule(r->step_, kTraffic, [self] { self->traffic_step(); });
  if (progress) progress->set(RunPhase::kRunning);
  return r;
}

void ScenarioRun::fail(Status st) {
  if (status_ && !st) status_ = std::move(st);
}

// The traffic step that ends now: background arrivals, the driven actors' commands and the scripted
// actors' places over the step, SUMO's step; then this time's other events.
void ScenarioRun::traffic_step() {
  SumoTraffic& traffic = *traffic_;
  const Time now = queue_.now();
  const double next_s = now.seconds();
  const auto& routes = sc_.background.routes;
  const auto next_route = [&]() -> const std::vector<std::string>& {
    return routes.empty() ? sc_.background.edges : routes[static_cast<std::size_t>(background_count_) % routes.size()];
  };
  while (next_background_s_ <= next_s) {
    const std::string name = "bg_" + std::to_string(background_count_);
    if (auto st = traffic.add_background(name, sc_.background.vtype, next_route()); !st) return fail(st);
    ++background_count_;
    next_background_s_ += background_rng_->exponential(background_rate_per_s_);
  }
  // background_count: keep that many in the network (in it, or waiting to enter); each newcomer
  // enters anywhere free along its route's first edge, so the network fills at once.
  if (const int keep = sc_.config.background.count; keep > 0 && sc_.config.background.enabled && !sc_.background.edges.empty()) {
    std::set<std::string> present;
    for (const auto& v : traffic.world().vehicles)
      if (v.role == Role::kBackground) present.insert(v.name);
    for (auto it = background_alive_.begin(); it != background_alive_.end();) {
      if (present.contains(it->first)) it->second = true;
      if (it->second && !present.contains(it->first)) it = background_alive_.erase(it);  // arrived
      else ++it;
    }
    while (static_cast<int>(background_alive_.size()) < keep) {
      const std::string name = "bg_" + std::to_string(background_count_);
      if (auto st = traffic.add_background(name, sc_.background.vtype, next_route(), "random_free"); !st) return fail(st);
      ++background_count_;
      background_alive_.emplace(name, false);
    }
  }
  // Driven actors (modes single, autocast, oracle) follow their controllers; the rest follow their
  // scripted paths at their scripted speeds and never react (mode none: everyone).
  const scenarios::OutcomeConfig& oc = sc_.config.outcome;
  commands_.clear();
  if (coop_) coop_->commands(step_, commands_);
  bool moving_left = false;
  bool both_clear = true;  // ego and collider both past the conflict point: nothing more can happen
  // The ego got through: its goal past the conflict point, or the end of its route.
  const auto note_ego = [&](const ActorPlan& a, double s) {
    if (a.role != Role::kEgo) return;
    if (s >= a.path.length_m() - oc.route_end_margin_m || (a.conflict_s_m >= 0 && s >= a.conflict_s_m + oc.clear_past_conflict_m))
      ego_cleared_ = true;
  };
  for (std::size_t k = 0; k < plan_.actors.size(); ++k) {
    const ActorPlan& a = plan_.actors[k];
    if (done_[k] || (sumo_ego_ && !ego_driving_)) continue;  // SUMO drives a --set ego until it is taken over
    const ActorCommand* cmd = nullptr;
    for (const auto& c : commands_)
      if (c.actor == k) cmd = &c;
    if (cmd) {
      traffic.place_actor(a.id, cmd->pose, cmd->speed_mps);
      const double s = a.path.project(cmd->pose.position());
      note_ego(a, s);
      if (sumo_ego_) ego_last_s_m_ = s;
      if (s < a.path.length_m() - oc.route_end_margin_m) moving_left = true;
      if (a.conflict_s_m >= 0 && s < a.conflict_s_m + oc.clear_past_conflict_m) both_clear = false;
      continue;
    }
    if (coop_ && coop_->drives(k)) {  // before its first plan: where the script puts it
      moving_left = true;
      both_clear = false;
      traffic.place_actor(a.id, a.path.pose_at(a.start_s_m + a.speed_mps * next_s), a.speed_mps);
      continue;
    }
    const double s = a.start_s_m + a.speed_mps * next_s;
    note_ego(a, s);
    if (s >= a.path.length_m()) {
      done_[k] = true;
      if (auto st = traffic.remove_actor(a.id); !st) return fail(st);
      continue;
    }
    if (a.speed_mps > 0) moving_left = true;
    if (a.conflict_s_m >= 0 && s < a.conflict_s_m + oc.clear_past_conflict_m) both_clear = false;
    traffic.place_actor(a.id, a.path.pose_at(s), a.speed_mps);
  }
  if (auto st = traffic.step(); !st) return fail(st);
  if (progress_) progress_->sim_ns.store(traffic.now().ns, std::memory_order_relaxed);
  queue_.schedule(now, kOutcome, [this] {
    metrics_->observe(traffic_->world());
    ++out_.traffic_steps;
    out_.max_vehicles = std::max(out_.max_vehicles, traffic_->vehicle_count());
    if (!sc_.sumocfg.empty())
      for (const auto& v : traffic_->world().vehicles) departed_.insert(v.name);
  });
  // Decision intervals: at the first step, then every T_d.
  if (coop_ && (first_decision_ || now.ns % sc_.config.run.decision_interval.ns == 0)) {
    queue_.schedule(now, kFleet, [this] { join_fleet(); });
    queue_.schedule(now, kDecision, [this] {
      if (sumo_ego_ && !ego_driving_) take_over_ego();
      fail(coop_->decide(traffic_->world()));
    });
  }
  // The outcome is settled a while after a crash, or once no scripted actor is still moving. A
  // standoff runs on: it is a deadlock only if the ego never gets through.
  queue_.schedule(now, kStepEnd, [this, moving_left, both_clear] {
    if (metrics_->crashed() && !stop_at_) stop_at_ = queue_.now() + Time::from_seconds(sc_.config.outcome.settle_after_crash_s);
    // A SUMO configuration has no scripted actors: it runs to the timeout, or with --set ego until the
    // ego reached its route's end (or left: SUMO let it arrive) or a while after it crashed.
    const bool crash_settled = stop_at_ && queue_.now() >= *stop_at_;
    // SUMO lets a taken-over vehicle arrive once its front passes its route's end (it keeps its route).
    if (ego_driving_ && !traffic_->world().find(VehicleId{0}) && !plan_.actors.empty()) {
      const ActorPlan& ego = plan_.actors.front();
      if (ego_last_s_m_ >= ego.path.length_m() - ego_length_m_ - sc_.config.outcome.route_end_margin_m) ego_cleared_ = true;
    }
    const bool settled = sc_.sumocfg.empty()
                             ? crash_settled || !moving_left || both_clear
                             : ego_driving_ && (crash_settled || ego_cleared_ || !traffic_->world().find(VehicleId{0}));
    if (settled || queue_.now() >= end_) finished_ = true;
    step_done_ = true;
  });
  queue_.schedule(now + step_, kTraffic, [this] { traffic_step(); });
}

// Vehicles join and leave the fleet; each one that joined gets its frames: at once at the first
// decision interval, else from its LiDAR's next frame time on.
void ScenarioRun::join_fleet() {
  auto joined = coop_->update_fleet(traffic_->world());
  if (!joined) return fail(joined.error());
  const Time now = queue_.now();
  // A --set ego's slot is an actor's: its frames start with the first decision interval it is in the
  // world (at the first interval with everyone's, if it is there; a frame of an absent vehicle ends its chain).
  if (sumo_ego_ && !ego_frames_ && traffic_->world().find(VehicleId{0})) {
    ego_frames_ = true;
    if (!first_decision_) joined->push_back(SensorSlot{0});
  }
  for (SensorSlot s : *joined) {
    const Time at = first_decision_ ? now : coop_->next_frame(s, now);
    const std::uint64_t tenure = coop_->tenure(s);
    const auto slot = static_cast<std::size_t>(s.value);
    queue_.schedule(at, kSensorFrame, [this, slot, tenure] { sensor_frame(slot, tenure); });
  }
  first_decision_ = false;
}

// One LiDAR frame of the slot's current holder, and its next one on its phase grid. The frames due at
// one moment are collected and sensed together (on the worker pool) by one event after them at the
// same time and priority: nothing runs between same-time frames, and each touches only its vehicle.
void ScenarioRun::sensor_frame(std::size_t slot, std::uint64_t tenure) {
  pending_frames_.push_back({slot, tenure});
  if (frames_flush_due_) return;
  frames_flush_due_ = true;
  queue_.schedule(queue_.now(), kSensorFrame, [this] { sense_pending(); });
}

void ScenarioRun::sense_pending() {
  frames_flush_due_ = false;
  std::vector<PendingFrame> batch;
  batch.swap(pending_frames_);
  std::vector<PendingFrame> due;
  std::vector<SensorSlot> slots;
  for (const PendingFrame& p : batch) {
    const SensorSlot s{static_cast<int>(p.slot)};
    if (coop_->tenure(s) != p.tenure) continue;  // another vehicle holds the slot now
    due.push_back(p);
    slots.push_back(s);
  }
  const WorldSnapshot& world = traffic_->world();
  std::vector<bool> sensed;
  if (auto st = coop_->sense_all(slots, world, sensed); !st) return fail(st);
  for (std::size_t i = 0; i < due.size(); ++i) {
    if (!sensed[i]) continue;  // the vehicle left
    const SensorSlot s = slots[i];
    frames_.push_back({coop_->vehicle_name(s), queue_.now(), world.time});
    const Time next = coop_->next_frame(s, queue_.now() + Time::from_ns(1));  // the first frame is off the grid
    const std::size_t slot = due[i].slot;
    const std::uint64_t tenure = due[i].tenure;
    queue_.schedule(next, kSensorFrame, [this, slot, tenure] { sensor_frame(slot, tenure); });
  }
}

// The --set ego departed: from now on the planner drives it along its SUMO route's lanes, at the
// lowest speed limit of its route's lanes (the planner has one target speed), at most its vType's maxSpeed.
void ScenarioRun::take_over_ego() {
  const VehicleState* found = traffic_->world().find(VehicleId{0});
  if (!found) return;
  const VehicleState v = *found;
  const std::string where = "--set ego = " + v.name + " (" + sc_.sumocfg.string() + ")";
  auto route = traffic_->take_over(v.name);
  if (!route) return fail(route.error());
  auto lanes = route_lanes(network_, route->lane, route->edges);
  if (!lanes) return fail(Error{where + ": " + lanes.error().message});
  auto path = lane_chain_path(network_, lanes->normal);
  if (!path) return fail(Error{where + ": " + path.error().message});
  ActorPlan& a = plan_.actors.front();
  a.vtype = v.vtype;
  a.edges = route->edges;
  a.path = std::move(*path);
  a.start_s_m = a.path.project(v.pose.position());
  double speed = route->max_speed_mps;
  for (const auto& id : lanes->normal) speed = std::min(speed, network_.find_lane(id)->speed_limit_mps);
  ego_driving_ = true;
  ego_length_m_ = v.length_m;
  fail(coop_->add_ego(network_, lanes->with_internal, v, speed));
}

Status ScenarioRun::ego_status() const {
  if (!sumo_ego_ || ego_driving_) return ok_status();
  return Error{"--set ego = " + sc_.config.equip.ego + " (" + sc_.sumocfg.string() + "): did not depart by the run's end at " +
               std::to_string(traffic_->now().seconds()) + " s (timeout_s = " + std::to_string(sc_.config.run.timeout.seconds()) + ")"};
}

Status ScenarioRun::step() {
  step_done_ = false;
  while (!step_done_ && status_.ok() && queue_.run_next()) {}
  return status_;
}

RunOutput ScenarioRun::finish() {
  out_.result = metrics_->result(ego_cleared_);
  out_.series = metrics_->series();
  out_.contacts = metrics_->contacts();
  if (coop_) {
    coop_->fill(out_.result, out_.schedules, out_.deliveries);
    out_.equipped = coop_->equipped_vehicles();
    out_.regions = coop_->regions();
    const auto rsus = coop_->rsu_positions();
    for (std::size_t k = 0; k < rsus.size(); ++k) out_.rsus.push_back({"rsu_" + std::to_string(k), rsus[k].x(), rsus[k].y()});
  }
  out_.departed = static_cast<int>(departed_.size());
  out_.result.fingerprint = results::fingerprint(out_.series, out_.deliveries);
  out_.record.sim_s = traffic_->now().seconds();
  out_.record.wall_s = wall_now_s() - wall_start_s_;
  return std::move(out_);
}

Expected<SceneAt> scene_when(const scenarios::Scenario& sc,
                             const std::function<bool(const WorldSnapshot&, const ScenarioPlan&)>& stop) {
  auto run = ScenarioRun::start(sc);
  if (!run) return run.error();
  do {
    if (auto st = (*run)->step(); !st) return st.error();
  } while (!(*run)->finished() && !stop((*run)->world(), (*run)->plan()));
  return SceneAt{(*run)->network(), (*run)->world(), (*run)->plan()};
}

Expected<SceneAt> scene_at(const scenarios::Scenario& sc, double t_s) {
  const Time at = Time::from_seconds(t_s);
  return scene_when(sc, [at](const WorldSnapshot& w, const ScenarioPlan&) { return w.time >= at; });
}

Expected<RunOutput> run_scenario(const scenarios::Scenario& sc, bool* input_error, RunProgress* progress) {
  if (input_error) *input_error = false;
  if (!sc.sumocfg.empty() && sc.config.mode == scenarios::Mode::kNone) {  // traffic only: no sensing
    if (auto st = check_sumocfg_ego(sc); !st) {  // ScenarioRun::start checks it on the other path
      if (input_error) *input_error = true;
      return st.error();
    }
    RunOutput out;
    const double t0 = wall_now_s();
    out.record = run_record(sc);
    auto r = run_sumocfg(sc, std::move(out), input_error, progress);
    if (r) r->record.wall_s = wall_now_s() - t0;
    return r;
  }
  auto run = ScenarioRun::start(sc, {}, input_error, progress);
  if (!run) return run.error();
  while (!(*run)->finished())
    if (auto st = (*run)->step(); !st) return st.error();
  if (auto st = (*run)->ego_status(); !st) {
    if (input_error) *input_error = true;
    return st.error();
  }
  return (*run)->finish();
}

}  // namespace autocast::sim
