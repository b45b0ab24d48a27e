// The schedulers a run can name (`--set scheduler=NAME`): one table, each name mapped to the function
// that schedules (a scheduler is a pure function of the problem and, for the random baselines, of
// options.seed). The parameter schema (scenarios/params.cc) takes its accepted names and their help
// from this table, so `autocast scenarios` and the `--set` checks follow it by themselves; the run
// loop looks a name up once and calls it. Adding a scheduler is a file with its function, one line in
// registry.cc and its tests (docs/extending.md walks through one).
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "scheduler/algorithms.h"
#include "scheduler/problem.h"

namespace autocast::scheduler {

using ScheduleFn = Expected<Schedule> (*)(const SchedulingProblem& problem, const SchedulerOptions& options);

struct SchedulerEntry {
  std::string_view name;  // what --set scheduler= accepts
  std::string_view doc;   // one line for the parameter's help
  ScheduleFn schedule;
};

// Every registered scheduler, in registration order (the order `autocast scenarios` lists them).
std::span<const SchedulerEntry> registered_schedulers();
// The entry of `name`; an Error listing the registered names when there is none.
Expected<const SchedulerEntry*> find_scheduler(std::string_view name);
std::vector<std::string> scheduler_names();

}  // namespace autocast::scheduler
