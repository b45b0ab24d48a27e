#include "scheduler/registry.h"

#include <array>

namespace autocast::scheduler {
namespace {

template <Algorithm A>
Expected<Schedule> builtin(const SchedulingProblem& problem, const SchedulerOptions& options) {
  return run_scheduler(A, problem, options);
}

// The registration: one line per scheduler.
constexpr std::array kSchedulers{
    SchedulerEntry{"greedy", "Algorithm 1: max-weight per frame by H/s (the chapter's AutoCast)", builtin<Algorithm::kGreedy>},
    SchedulerEntry{"fptas", "per-frame knapsack by the FPTAS, (1 - eps) of each frame's optimum", builtin<Algorithm::kFptas>},
    SchedulerEntry{"optimal", "exact: MDP backward induction when small, else the exact knapsack per frame", builtin<Algorithm::kOptimal>},
    SchedulerEntry{"agnostic", "baseline of 4.4.1: every object, shuffled, frames filled in that order", builtin<Algorithm::kAgnostic>},
    SchedulerEntry{"round_robin", "baseline in the chapter's words: cars take turns from a random start car", builtin<Algorithm::kRoundRobin>},
};

}  // namespace

std::span<const SchedulerEntry> registered_schedulers() { return kSchedulers; }

Expected<const SchedulerEntry*> find_scheduler(std::string_view name) {
  std::string names;
  for (const SchedulerEntry& e : kSchedulers) {
    if (e.name == name) return &e;
    names += (names.empty() ? "" : ", ") + std::string(e.name);
  }
  return Error{"scheduler '" + std::string(name) + "': expected one of " + names};
}

std::vector<std::string> scheduler_names() {
  std::vector<std::string> out;
  for (const SchedulerEntry& e : kSchedulers) out.emplace_back(e.name);
  return out;
}

}  // namespace autocast::scheduler
