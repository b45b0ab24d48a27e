#include "tools/studies/sweep.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "scheduler/evaluate.h"

namespace autocast::scheduler {
namespace {

Expected<std::int64_t> positive_int(std::string_view key, std::string_view value) {
  AC_ASSIGN_OR_RETURN(const double x, parse_set_number(key, value));
  if (x < 1 || x != std::floor(x) || x > 9e18) {
    return Error{"--set " + std::string(key) + "=" + std::string(value) + ": expected a positive integer"};
  }
  return static_cast<std::int64_t>(x);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

Status set_sweep_param(SweepConfig& c, std::string_view key, std::string_view value) {
  if (key == "fptas_epsilon") {
    AC_ASSIGN_OR_RETURN(const double x, parse_set_number(key, value));
    if (!(x > 0.0 && x < 1.0)) return Error{"--set fptas_epsilon=" + std::string(value) + ": expected 0 < eps < 1"};
    c.scheduler.fptas.epsilon = x;
    return ok_status();
  }
  auto set_int = [&](auto& field) -> Status {
    AC_ASSIGN_OR_RETURN(const std::int64_t x, positive_int(key, value));
    field = static_cast<std::remove_reference_t<decltype(field)>>(x);
    return ok_status();
  };
  if (key == "fptas_max_cells") return set_int(c.fptas_max_cells);
  if (key == "optimal_max_mdp_items") {
    Status st = set_int(c.scheduler.optimal.max_mdp_items);
    if (st.ok() && c.scheduler.optimal.max_mdp_items > 24) return Error{"--set optimal_max_mdp_items=" + std::string(value) + ": expected <= 24"};
    return st;
  }
  if (key == "optimal_max_cells") return set_int(c.scheduler.optimal.max_knapsack_cells);
  if (key == "instances") return set_int(c.instances);
  if (key == "repeats") return set_int(c.repeats);
  Status st = set_generator_param(c.generator, key, value);
  if (!st.ok() && st.error().message.rfind("unknown generator key", 0) == 0) {
    return Error{"unknown --set key '" + std::string(key) +
                 "' (scheduler keys: fptas_epsilon, fptas_max_cells, optimal_max_mdp_items, optimal_max_cells, "
                 "instances, repeats; " + st.error().message.substr(st.error().message.find("expected one of")) };
  }
  return st;
}

Expected<SweepResult> run_sweep(const SweepConfig& cfg, const std::function<void(const SweepRow&)>& progress) {
  if (cfg.instances < 1 || cfg.repeats < 1) return Error{"sweep: instances and repeats must be >= 1"};
  SweepResult result;
  for (int vehicles : cfg.vehicles) {
    if (vehicles < 1) return Error{"sweep: vehicle count " + std::to_string(vehicles) + " (expected >= 1)"};
    std::vector<GeneratedInstance> inst;
    for (int k = 0; k < cfg.instances; ++k) {
      AC_ASSIGN_OR_RETURN(GeneratedInstance g, generate_intersection(cfg.generator, vehicles, cfg.seed,
                                                                     static_cast<std::uint64_t>(vehicles) * 1000 + k));
      inst.push_back(std::move(g));
    }
    double ub_sum = 0.0;
    bool ub_ok = true;
    for (const auto& g : inst) {
      Expected<double> ub = optimal_upper_bound(g.problem, cfg.scheduler.optimal.max_knapsack_cells);
      if (!ub.ok()) { ub_ok = false; break; }
      ub_sum += *ub;
    }
    for (Algorithm a : kAllAlgorithms) {
      SweepRow row;
      row.vehicles = vehicles;
      row.algorithm = std::string(algorithm_name(a));
      if (ub_ok) row.upper_bound = ub_sum / cfg.instances;
      if (a == Algorithm::kFptas) {
        for (const auto& g : inst) {
          const std::int64_t cells = fptas_cells_estimate(g.problem, cfg.scheduler.fptas.epsilon) *
                                     static_cast<std::int64_t>(g.problem.frames.size());
          if (cells > cfg.fptas_max_cells) {
            row.skipped = true;
            row.reason = "FPTAS needs ~" + std::to_string(cells) + " DP cells > fptas_max_cells " +
                         std::to_string(cfg.fptas_max_cells) + " (O(N n^2/eps))";
            break;
          }
        }
      }
      std::vector<double> times;
      double scheduled = 0.0, delivered = 0.0, demand = 0.0;
      for (std::size_t k = 0; k < inst.size() && !row.skipped; ++k) {
        const SchedulingProblem& p = inst[k].problem;
        SchedulerOptions opts = cfg.scheduler;
        opts.seed = cfg.seed * 7919 + k;  // the baselines' shuffles, per instance
        Expected<Schedule> s = run_scheduler(a, p, opts);
        if (!s.ok()) {
          row.skipped = true;
          row.reason = s.error().message;
          break;
        }
        times.push_back(s->compute_ms);
        // Slow algorithms are timed once: repeating a multi-second run adds nothing but wall time.
        for (int r = 1; r < cfg.repeats && s->compute_ms < 1000.0; ++r) {
          Expected<Schedule> again = run_scheduler(a, p, opts);
          if (again.ok()) times.push_back(again->compute_ms);
        }
        RngStream rng(cfg.seed, "scheduler.evaluate", static_cast<std::uint64_t>(vehicles) * 1000 + k);
        const Evaluation ev = evaluate(p, *s, rng);
        // Instances of one count may need different exact methods (e.g. mdp_exact and per_frame_knapsack).
        if (row.method.empty()) row.method = s->method;
        else if (("+" + row.method + "+").find("+" + s->method + "+") == std::string::npos) row.method += "+" + s->method;
        row.total_reward += ev.scheduled_reward / cfg.instances;
        row.expected_reward += ev.expected_reward / cfg.instances;
        row.delivered_reward += ev.delivered_reward / cfg.instances;
        row.objects_sent += static_cast<double>(ev.objects_sent) / cfg.instances;
        row.objects_per_vehicle += inst[k].mean_objects_per_vehicle / cfg.instances;
        std::size_t pairs_useful = 0;
        for (const SchedObject& o : p.objects) pairs_useful += o.interests.size();
        const double objects = std::max(1, p.num_objects());
        row.useful_object_share += inst[k].relevant_objects / objects / cfg.instances;
        row.useful_pair_share += static_cast<double>(pairs_useful) / (objects * std::max(1, p.num_vehicles() - 1)) / cfg.instances;
        for (const auto& frame : s->frames) {
          for (const ScheduledTx& tx : frame) row.sent_bytes += static_cast<double>(p.objects[tx.object].size_bytes) / cfg.instances;
        }
        row.demand_reward += ev.demand_reward / cfg.instances;
        scheduled += ev.scheduled_reward;
        delivered += ev.delivered_reward;
        demand += ev.demand_reward;
        ++row.instances;
        const bool latency_panel = std::find(cfg.latency_vehicles.begin(), cfg.latency_vehicles.end(), vehicles) !=
                                   cfg.latency_vehicles.end();
        if (k == 0 && latency_panel && (a == Algorithm::kGreedy || a == Algorithm::kAgnostic)) {
          for (const ObjectOutcome& o : ev.objects) {
            result.latency.push_back(LatencyPoint{vehicles, row.algorithm, static_cast<double>(o.latency.ns) * 1e-6,
                                                  o.normalized_reward, o.scheduled_reward, o.delivered_reward});
          }
        }
      }
      if (!row.skipped) {
        row.reward_ratio = scheduled > 0.0 ? delivered / scheduled : 1.0;
        row.demand_ratio = demand > 0.0 ? delivered / demand : 1.0;
        row.compute_ms = median(times);
        row.compute_ms_max = times.empty() ? 0.0 : *std::max_element(times.begin(), times.end());
      }
      if (progress) progress(row);
      result.rows.push_back(std::move(row));
    }
  }
  return result;
}

}  // namespace autocast::scheduler
