#include "sim/run.h"

#include <algorithm>
#include <set>

#include "results/fingerprint.h"
#include "sim/actor_plan.h"
#include "sim/cooperation.h"
#include "sim/core/rng.h"
#include "sim/run_clock.h"
#include "sim/sumo_traffic.h"

// The event loop of a run (sim/run.h): traffic steps, outcome sampling, fleet updates, LiDAR frames,
// decision intervals and the end-of-step check; the set-up is sim/run_setup.cc.

namespace autocast::sim {

ScenarioRun::~ScenarioRun() = default;

const WorldSnapshot& ScenarioRun::world() const { return traffic_->world(); }

CooperationFrame ScenarioRun::frame() const { return coop_ ? coop_->frame() : CooperationFrame{}; }

void ScenarioRun::measure_lidar_cpu() {
  if (coop_) coop_->measure_lidar_cpu();
}
double ScenarioRun::lidar_cpu_s() const { return coop_ ? coop_->lidar_cpu_s() : 0.0; }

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
    if (now < a.enter) {  // a source's stream car still to come
      moving_left = true;
      continue;
    }
    if (coop_ && a.enter.ns > 0 && now == a.enter) entered_.push_back(k);
    // Scripted, along its path from where and when it entered.
    const double t_s = (now - a.enter).seconds();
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
      traffic.place_actor(a.id, a.path.pose_at(a.start_s_m + a.speed_mps * t_s), a.speed_mps);
      continue;
    }
    const double s = a.start_s_m + a.speed_mps * t_s;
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
  // A source's stream car that entered now: its frames start with it (an actor's slot is its index).
  for (std::size_t k : entered_)
    if (!first_decision_) joined->push_back(SensorSlot{static_cast<int>(k)});
  entered_.clear();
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

}  // namespace autocast::sim
