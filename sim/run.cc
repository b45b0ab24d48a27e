#include "sim/run.h"

#include <algorithm>
#include <chrono>
#include <set>
#include <cstdio>

#include "sim/actor_plan.h"
#include "sim/cooperation.h"
#include "sim/core/build_info.h"
#include "sim/core/rng.h"
#include "sim/sumo_traffic.h"

#ifndef AUTOCAST_VERSION
#define AUTOCAST_VERSION "0.0.0"
#endif

namespace autocast::sim {

std::string program_version() { return AUTOCAST_VERSION; }

std::string run_id(const scenarios::Scenario& sc) {
  const std::string key = sc.name + "\n" + sc.params.to_json();
  // Two independent 64-bit FNV-1a hashes (different salts) -> 128 bits, printed as hex.
  char hex[33];
  std::snprintf(hex, sizeof hex, "%016llx%016llx", static_cast<unsigned long long>(fnv1a64(key)),
                static_cast<unsigned long long>(fnv1a64("autocast-run\n" + key)));
  return hex;
}

results::RunRecord run_record(const scenarios::Scenario& sc) {
  results::RunRecord rec;
  rec.run_id = run_id(sc);
  rec.scenario = sc.name;
  rec.mode = sc.params.get_string("mode");
  rec.params_json = sc.params.to_json();
  rec.seed = static_cast<std::uint64_t>(sc.params.get_int("seed"));
  rec.program_version = program_version();
  rec.build = build_source();
  return rec;
}

namespace {

Expected<RunOutput> run_sumocfg(const scenarios::Scenario& sc, RunOutput out) {
  SumoOptions opt;
  opt.sumocfg = sc.sumocfg;
  opt.step = Time::from_ms(sc.params.get_int("step_ms"));
  opt.seed = static_cast<std::uint64_t>(sc.params.get_int("seed"));
  auto traffic = SumoTraffic::start(opt);
  if (!traffic) return traffic.error();
  auto net = (*traffic)->read_network();
  if (!net) return net.error();
  const Time end = Time::from_seconds(sc.params.get_double("timeout_s"));
  results::Metrics metrics;
  std::set<std::string> seen;
  while ((*traffic)->now() < end) {
    if (auto st = (*traffic)->step(); !st) return st.error();
    const auto& w = (*traffic)->world();
    metrics.observe(w);
    out.max_vehicles = std::max(out.max_vehicles, static_cast<int>(w.vehicles.size()));
    for (const auto& v : w.vehicles) seen.insert(v.name);
    ++out.traffic_steps;
  }
  out.departed = static_cast<int>(seen.size());
  out.result = metrics.result();
  out.series = metrics.series();
  out.record.sim_s = (*traffic)->now().seconds();
  return out;
}

}  // namespace

namespace {
double wall_now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

ScenarioRun::~ScenarioRun() = default;

const WorldSnapshot& ScenarioRun::world() const { return traffic_->world(); }

CooperationFrame ScenarioRun::frame() const { return coop_ ? coop_->frame() : CooperationFrame{}; }

Expected<std::unique_ptr<ScenarioRun>> ScenarioRun::start(const scenarios::Scenario& sc) {
  std::unique_ptr<ScenarioRun> r(new ScenarioRun());
  r->wall_start_s_ = wall_now_s();
  r->sc_ = sc;
  RunOutput& out = r->out_;
  out.record = run_record(sc);

  auto net_file = scenarios::build_network(sc.network_prefix);
  if (!net_file) return net_file.error();
  SumoOptions opt;
  opt.net_file = *net_file;
  opt.step = Time::from_ms(sc.params.get_int("step_ms"));
  opt.seed = out.record.seed;
  auto started = SumoTraffic::start(opt);
  if (!started) return started.error();
  r->traffic_ = std::move(*started);
  SumoTraffic& traffic = *r->traffic_;
  auto net = traffic.read_network();
  if (!net) return net.error();
  r->network_ = std::move(*net);
  auto plan = plan_scenario(sc, r->network_);
  if (!plan) return plan.error();
  r->plan_ = std::move(*plan);

  for (const auto& vt : sc.vtypes)
    if (auto st = traffic.add_vtype(vt.id, {vt.sumo_vclass, vt.length_m, vt.width_m, vt.height_m}); !st) return st.error();
  for (const auto& a : r->plan_.actors) {
    if (auto st = traffic.add_actor(a.id, a.role, a.vtype, a.edges); !st) return st.error();
    traffic.place_actor(a.id, a.path.pose_at(a.start_s_m), a.speed_mps);
  }
  // Background stream: Poisson arrivals from our own stream (SUMO's flows would draw from SUMO's RNG).
  if (sc.params.get_bool("background") && !sc.background.edges.empty()) {
    r->background_rng_.emplace(out.record.seed, "background");
    r->background_rate_per_s_ = sc.params.get_double("background_veh_per_h") / 3600.0;
    if (r->background_rate_per_s_ > 0) r->next_background_s_ = r->background_rng_->exponential(r->background_rate_per_s_);
  }
  results::MetricsParams mp;
  mp.near_miss_m = sc.params.get_double("near_miss_m");
  mp.deadlock_after_s = sc.params.get_double("deadlock_s");
  r->metrics_ = std::make_unique<results::Metrics>(mp);
  r->step_ = opt.step;
  r->end_ = Time::from_seconds(sc.params.get_double("timeout_s"));
  r->done_.assign(r->plan_.actors.size(), false);
  if (out.record.mode != "none") {
    auto coop = Cooperation::create(sc, r->network_, r->plan_);
    if (!coop) return coop.error();
    r->coop_ = std::move(*coop);
  }
  return r;
}

Status ScenarioRun::step() {
  SumoTraffic& traffic = *traffic_;
  const double next_s = (traffic.now() + step_).seconds();
  while (next_background_s_ <= next_s) {
    const std::string name = "bg_" + std::to_string(background_count_++);
    if (auto st = traffic.add_background(name, sc_.background.vtype, sc_.background.edges); !st) return st;
    next_background_s_ += background_rng_->exponential(background_rate_per_s_);
  }
  // Driven actors (modes single, autocast, oracle) follow their controllers; the rest follow their
  // scripted paths at their scripted speeds and never react (mode none: everyone).
  commands_.clear();
  if (coop_) coop_->commands(step_, commands_);
  bool moving_left = false;
  bool both_clear = true;  // ego and collider both 20 m past the conflict point: nothing more can happen
  for (std::size_t k = 0; k < plan_.actors.size(); ++k) {
    const ActorPlan& a = plan_.actors[k];
    if (done_[k]) continue;
    const ActorCommand* cmd = nullptr;
    for (const auto& c : commands_)
      if (c.actor == k) cmd = &c;
    if (cmd) {
      traffic.place_actor(a.id, cmd->pose, cmd->speed_mps);
      const double s = a.path.project(cmd->pose.position());
      if (s < a.path.length_m() - 1.0) moving_left = true;
      if (a.conflict_s_m >= 0 && s < a.conflict_s_m + 20.0) both_clear = false;
      continue;
    }
    if (coop_ && coop_->drives(k)) {  // before its first plan: where the script puts it
      moving_left = true;
      both_clear = false;
      traffic.place_actor(a.id, a.path.pose_at(a.start_s_m + a.speed_mps * next_s), a.speed_mps);
      continue;
    }
    const double s = a.start_s_m + a.speed_mps * next_s;
    if (s >= a.path.length_m()) {
      done_[k] = true;
      if (auto st = traffic.remove_actor(a.id); !st) return st;
      continue;
    }
    if (a.speed_mps > 0) moving_left = true;
    if (a.conflict_s_m >= 0 && s < a.conflict_s_m + 20.0) both_clear = false;
    traffic.place_actor(a.id, a.path.pose_at(s), a.speed_mps);
  }
  if (auto st = traffic.step(); !st) return st;
  metrics_->observe(traffic.world());
  if (coop_)
    if (auto st = coop_->after_step(traffic.world()); !st) return st;
  ++out_.traffic_steps;
  out_.max_vehicles = std::max(out_.max_vehicles, traffic.vehicle_count());
  // The outcome is settled one second after a crash, or once no scripted actor is still moving.
  if (metrics_->crashed() && !stop_at_) stop_at_ = traffic.now() + Time::from_seconds(1.0);
  if ((stop_at_ && traffic.now() >= *stop_at_) || !moving_left || both_clear || metrics_->deadlocked() ||
      traffic.now() >= end_)
    finished_ = true;
  return ok_status();
}

RunOutput ScenarioRun::finish() {
  out_.result = metrics_->result();
  out_.series = metrics_->series();
  out_.contacts = metrics_->contacts();
  if (coop_) coop_->fill(out_.result, out_.schedules, out_.deliveries);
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

Expected<RunOutput> run_scenario(const scenarios::Scenario& sc) {
  if (!sc.sumocfg.empty()) {
    RunOutput out;
    const double t0 = wall_now_s();
    out.record = run_record(sc);
    auto r = run_sumocfg(sc, std::move(out));
    if (r) r->record.wall_s = wall_now_s() - t0;
    return r;
  }
  auto run = ScenarioRun::start(sc);
  if (!run) return run.error();
  while (!(*run)->finished())
    if (auto st = (*run)->step(); !st) return st.error();
  return (*run)->finish();
}

}  // namespace autocast::sim
