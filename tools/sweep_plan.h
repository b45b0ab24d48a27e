// A sweep file expanded into the run ids it will store, and the checks that tie a results database to
// one sweep: `sweep --slurm` (which shard lacks which runs) and `merge --sweep` (refuse a database of
// another sweep file) share them.
#pragma once

#include <cstddef>
#include <set>
#include <string>
#include <vector>

#include "results/store.h"
#include "scenarios/sweep.h"
#include "sim/core/status.h"

namespace autocast::tools {

struct SweepPlan {
  scenarios::SweepSpec spec;
  std::vector<scenarios::SweepRun> runs;  // the full expansion, in order
  std::vector<std::string> ids;           // run id of runs[k]
};

// Loads, expands (with the CLI's --set lines) and resolves every run to its id.
Expected<SweepPlan> plan_sweep(const std::string& file, const std::vector<std::string>& sets);

// The run ids of shard i of n (scenarios::shard's split), in expansion order.
std::vector<std::string> shard_ids(const SweepPlan& plan, int i, int n);

// Error when `store` (the file `db`) holds a run whose id is not one of `ids`: it was written by
// another sweep file (or the same file with other --set values, or another shard). Names the
// database, how many runs are foreign, one of them (id, scenario) and `expected_from` (what ids are).
Status check_runs_belong(const results::Store& store, const std::string& db, const std::set<std::string>& ids,
                         const std::string& expected_from);

// How many of `ids` the store holds with status ok, and with status failed; and which of them it
// does not hold with status ok (failed or absent), in the order of `ids`.
struct RunCounts {
  std::size_t ok = 0;
  std::size_t failed = 0;
  std::vector<std::string> missing;
};
Expected<RunCounts> count_runs(const results::Store& store, const std::vector<std::string>& ids);

// What runs[k] for k in `which` will cost, from the wall time of the ok runs in the database
// `sample_db` (e.g. the database of the sweep's quick version, run on the machine that will run it):
// each run counts its scenario's mean there, or the mean over all sampled runs when its scenario
// has none. Error when the sample cannot be read or holds no ok run.
struct CostEstimate {
  double worker_hours = 0.0;        // one worker = one process running runs one after the other
  std::size_t runs = 0;             // runs priced
  std::size_t sample_runs = 0;      // ok runs the estimate rests on
  std::size_t unsampled_runs = 0;   // runs whose scenario the sample lacks (priced at the overall mean)
};
Expected<CostEstimate> estimate_cost(const std::vector<scenarios::SweepRun>& runs, const std::vector<std::size_t>& which,
                                     const std::string& sample_db);

// The estimate as the one line `sweep --dry-run` prints: worker-hours, and the wall hours with
// `parallel` workers running at once (sweep --jobs, or Slurm's tasks x --jobs).
std::string cost_line(const CostEstimate& e, int parallel, const std::string& what_parallel, const std::string& sample_db);

// A resumed sweep must not mix results of different code: Error naming the database, the other
// builds it holds (with their run counts) and this build. Runs stored before builds were recorded
// count as build "unknown".
Status check_builds(const results::Store& store, const std::string& db);

}  // namespace autocast::tools
