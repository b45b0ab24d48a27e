// The set-up of a run (sim/run.h): SUMO started on the built-in scenario's network with its actors
// placed, or on a user's .sumocfg (with a --set ego reserved); the metrics and the cooperation stages;
// a .sumocfg in mode none runs traffic only, without the event loop. The event loop is sim/run.cc.
#include <algorithm>
#include <set>

#include "results/fingerprint.h"
#include "scenarios/sumo_files.h"
#include "sim/actor_plan.h"
#include "sim/cooperation.h"
#include "sim/run.h"
#include "sim/run_clock.h"
#include "sim/sumo_traffic.h"

namespace autocast::sim {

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
    const bool later = a.enter.ns > 0;  // a source's stream car: placed when it enters
    AC_TRY(traffic.add_actor(a.id, a.role, a.vtype, a.edges, later));
    if (!later) traffic.place_actor(a.id, a.path.pose_at(a.start_s_m), a.speed_mps);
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
  if (c.cooperates()) {
    AC_ASSIGN_OR_RETURN(r->coop_, Cooperation::create(sc, r->network_, r->plan_));
  }
  ScenarioRun* self = r.get();
  r->queue_.schedule(r->step_, kTraffic, [self] { self->traffic_step(); });
  if (progress) progress->set(RunPhase::kRunning);
  return r;
}

Expected<RunOutput> run_scenario(const scenarios::Scenario& sc, bool* input_error, RunProgress* progress) {
  if (input_error) *input_error = false;
  if (!sc.sumocfg.empty() && !sc.config.cooperates()) {  // traffic only: no sensing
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
