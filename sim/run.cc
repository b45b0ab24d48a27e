#include "sim/run.h"

#include <algorithm>
#include <chrono>
#include <set>
#include <cstdio>

#include "sim/actor_plan.h"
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

Expected<RunOutput> run_scenario(const scenarios::Scenario& sc) {
  const auto wall_start = std::chrono::steady_clock::now();
  RunOutput out;
  out.record.run_id = run_id(sc);
  out.record.scenario = sc.name;
  out.record.mode = sc.params.get_string("mode");
  out.record.params_json = sc.params.to_json();
  out.record.seed = static_cast<std::uint64_t>(sc.params.get_int("seed"));
  out.record.program_version = program_version();
  auto finish = [&](Expected<RunOutput> r) {
    if (r) r->record.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return r;
  };
  if (!sc.sumocfg.empty()) return finish(run_sumocfg(sc, std::move(out)));

  auto net_file = scenarios::build_network(sc.network_prefix);
  if (!net_file) return net_file.error();
  SumoOptions opt;
  opt.net_file = *net_file;
  opt.step = Time::from_ms(sc.params.get_int("step_ms"));
  opt.seed = out.record.seed;
  auto started = SumoTraffic::start(opt);
  if (!started) return started.error();
  SumoTraffic& traffic = **started;
  auto net = traffic.read_network();
  if (!net) return net.error();
  auto plan = plan_scenario(sc, *net);
  if (!plan) return plan.error();

  for (const auto& vt : sc.vtypes)
    if (auto st = traffic.add_vtype(vt.id, {vt.sumo_vclass, vt.length_m, vt.width_m, vt.height_m}); !st) return st.error();
  for (const auto& a : plan->actors) {
    if (auto st = traffic.add_actor(a.id, a.role, a.vtype, a.edges); !st) return st.error();
    traffic.place_actor(a.id, a.path.pose_at(a.start_s_m), a.speed_mps);
  }

  // Background stream: Poisson arrivals from our own stream (SUMO's flows would draw from SUMO's RNG).
  const bool background = sc.params.get_bool("background") && !sc.background.edges.empty();
  RngStream bg_rng(out.record.seed, "background");
  const double bg_rate = sc.params.get_double("background_veh_per_h") / 3600.0;
  double next_bg_s = background && bg_rate > 0 ? bg_rng.exponential(bg_rate) : 1e300;
  int bg_count = 0;

  results::MetricsParams mp;
  mp.near_miss_m = sc.params.get_double("near_miss_m");
  mp.deadlock_after_s = sc.params.get_double("deadlock_s");
  results::Metrics metrics(mp);
  const Time step = opt.step;
  const Time end = Time::from_seconds(sc.params.get_double("timeout_s"));
  std::vector<bool> done(plan->actors.size(), false);
  std::optional<Time> stop_at;
  for (Time t{}; t < end; t += step) {
    const double next_s = (t + step).seconds();
    while (next_bg_s <= next_s) {
      const std::string name = "bg_" + std::to_string(bg_count++);
      if (auto st = traffic.add_background(name, sc.background.vtype, sc.background.edges); !st) return st.error();
      next_bg_s += bg_rng.exponential(bg_rate);
    }
    // Mode none: every actor follows its scripted path at its scripted speed and never reacts.
    bool moving_left = false;
    bool both_clear = true;  // ego and collider both 20 m past the conflict point: nothing more can happen
    for (std::size_t k = 0; k < plan->actors.size(); ++k) {
      const ActorPlan& a = plan->actors[k];
      if (done[k]) continue;
      const double s = a.start_s_m + a.speed_mps * next_s;
      if (s >= a.path.length_m()) {
        done[k] = true;
        if (auto st = traffic.remove_actor(a.id); !st) return st.error();
        continue;
      }
      if (a.speed_mps > 0) moving_left = true;
      if (a.conflict_s_m >= 0 && s < a.conflict_s_m + 20.0) both_clear = false;
      traffic.place_actor(a.id, a.path.pose_at(s), a.speed_mps);
    }
    if (auto st = traffic.step(); !st) return st.error();
    metrics.observe(traffic.world());
    ++out.traffic_steps;
    out.max_vehicles = std::max(out.max_vehicles, traffic.vehicle_count());
    // The outcome is settled one second after a crash, or once no scripted actor is still moving.
    if (metrics.crashed() && !stop_at) stop_at = traffic.now() + Time::from_seconds(1.0);
    if ((stop_at && traffic.now() >= *stop_at) || !moving_left || both_clear) break;
  }
  out.result = metrics.result();
  out.series = metrics.series();
  out.record.sim_s = traffic.now().seconds();
  return finish(std::move(out));
}

}  // namespace autocast::sim
