#include "tools/sweep_plan.h"

#include <algorithm>
#include <cstdio>
#include <map>

#include "scenarios/scenario.h"
#include "sim/core/build_info.h"
#include "sim/run.h"

namespace autocast::tools {

Expected<SweepPlan> plan_sweep(const std::string& file, const std::vector<std::string>& sets) {
  SweepPlan plan;
  AC_ASSIGN_OR_RETURN(plan.spec, scenarios::load_sweep(file));
  AC_ASSIGN_OR_RETURN(plan.runs, scenarios::expand_sweep(plan.spec, sets));
  plan.ids.reserve(plan.runs.size());
  for (const auto& r : plan.runs) {
    AC_ASSIGN_OR_RETURN(const auto sc, scenarios::load_scenario(r.scenario, r.assignments));
    plan.ids.push_back(sim::run_id(sc));
  }
  return plan;
}

std::vector<std::string> shard_ids(const SweepPlan& plan, int i, int n) {
  std::vector<std::string> out;
  for (const auto& r : scenarios::shard(plan.runs, i, n)) out.push_back(plan.ids[r.index]);
  return out;
}

Status check_runs_belong(const results::Store& store, const std::string& db, const std::set<std::string>& ids,
                         const std::string& expected_from) {
  AC_ASSIGN_OR_RETURN(const auto stored, store.list_runs());
  std::size_t foreign = 0;
  const results::RunRecord* first = nullptr;
  for (const auto& r : stored)
    if (!ids.count(r.run_id)) {
      if (!foreign++) first = &r;
    }
  if (!foreign) return ok_status();
  return Error{db + " holds " + std::to_string(foreign) + " of " + std::to_string(stored.size()) +
               " runs that are not in " + expected_from + " (e.g. run " + first->run_id + ", " +
               first->scenario + "): it comes from another sweep file or other --set values"};
}

Expected<RunCounts> count_runs(const results::Store& store, const std::vector<std::string>& ids) {
  AC_ASSIGN_OR_RETURN(const auto stored, store.list_runs());
  std::map<std::string, results::RunStatus> status;
  for (const auto& r : stored) status[r.run_id] = r.status;
  RunCounts c;
  for (const auto& id : ids) {
    const auto it = status.find(id);
    if (it != status.end() && it->second == results::RunStatus::kOk) {
      ++c.ok;
      continue;
    }
    if (it != status.end()) ++c.failed;
    c.missing.push_back(id);
  }
  return c;
}

Expected<CostEstimate> estimate_cost(const std::vector<scenarios::SweepRun>& runs, const std::vector<std::size_t>& which,
                                     const std::string& sample_db) {
  AC_ASSIGN_OR_RETURN(const auto sample, results::Store::open(sample_db, results::Store::Mode::kReadOnly));
  AC_ASSIGN_OR_RETURN(const auto stored, sample.list_runs());
  std::map<std::string, std::pair<double, std::size_t>> by_scenario;  // sum of wall s, runs
  double total_s = 0.0;
  CostEstimate e;
  for (const auto& r : stored) {
    if (r.status != results::RunStatus::kOk) continue;
    auto& [sum, n] = by_scenario[r.scenario];
    sum += r.wall_s;
    ++n;
    total_s += r.wall_s;
    ++e.sample_runs;
  }
  if (e.sample_runs == 0) return Error{sample_db + ": no ok run to estimate the cost from"};
  const double overall_s = total_s / static_cast<double>(e.sample_runs);
  double s = 0.0;
  for (const std::size_t k : which) {
    // The stored scenario name, which for a .sumocfg is not the path the sweep file gives.
    AC_ASSIGN_OR_RETURN(const auto sc, scenarios::load_scenario(runs[k].scenario, runs[k].assignments));
    const auto it = by_scenario.find(sc.name);
    if (it == by_scenario.end()) {
      ++e.unsampled_runs;
      s += overall_s;
    } else {
      s += it->second.first / static_cast<double>(it->second.second);
    }
  }
  e.runs = which.size();
  e.worker_hours = s / 3600.0;
  return e;
}

std::string cost_line(const CostEstimate& e, int parallel, const std::string& what_parallel, const std::string& sample_db) {
  parallel = std::max(1, parallel);
  char head[256];
  std::snprintf(head, sizeof head, "estimate: %.1f worker-hours for the %zu runs to run (%.1f h with %d %s), from %zu runs in ",
                e.worker_hours, e.runs, e.worker_hours / parallel, parallel, what_parallel.c_str(), e.sample_runs);
  std::string line = head + sample_db;
  if (e.unsampled_runs) line += ", " + std::to_string(e.unsampled_runs) + " runs of scenarios it lacks at its mean";
  return line;
}

Status check_builds(const results::Store& store, const std::string& db) {
  AC_ASSIGN_OR_RETURN(const auto stored, store.list_runs());
  auto shown = [](const std::string& b) { return b.empty() ? std::string("unknown") : b; };
  const std::string mine = shown(build_source());
  std::map<std::string, std::size_t> other;  // build -> runs
  for (const auto& r : stored)
    if (shown(r.build) != mine) ++other[shown(r.build)];
  if (other.empty()) return ok_status();
  std::string found;
  for (const auto& [build, n] : other) {
    if (!found.empty()) found += ", ";
    found += std::to_string(n) + (n == 1 ? " run" : " runs") + " from build " + build;
  }
  return Error{db + " holds " + found + " (this is " + mine +
               "): results of different code would mix; re-run into a new database, or pass --allow-mixed-builds"};
}

}  // namespace autocast::tools
