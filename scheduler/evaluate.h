// Evaluates a schedule under the channel: samples each (object, receiver) delivery with p_ij from a
// seeded stream (one Bernoulli draw per pair, in schedule order), and reports the chapter's metrics
// of §4.4.4: delivered reward, reward ratio, and each object's scheduled latency (Fig. 4.16).
#pragma once

#include <vector>

#include "scheduler/problem.h"
#include "sim/core/rng.h"

namespace autocast::scheduler {

struct ObjectOutcome {
  int object = 0;
  int frame = 0;
  Time latency{};                 // interval start -> end of its transmission (schedule_timing)
  double scheduled_reward = 0.0;  // sum_j y_o,j
  double delivered_reward = 0.0;  // sum_j y_o,j over receivers whose draw succeeded
  double normalized_reward = 0.0; // the chapter's normalized reward y/s (§4.2.2.3), as (H/s) / max over the instance
  bool operator==(const ObjectOutcome&) const = default;
};

struct Evaluation {
  double scheduled_reward = 0.0;  // sum over sent objects and interested receivers of y
  double expected_reward = 0.0;   // sum of y * p
  double delivered_reward = 0.0;  // sampled
  double demand_reward = 0.0;     // sum of y over ALL objects (what infinite bandwidth would schedule)
  double reward_ratio = 1.0;      // delivered / scheduled; 1 when nothing was scheduled (nothing promised)
  double demand_ratio = 1.0;      // delivered / demand; 1 when there is no demand
  int objects_sent = 0;
  std::vector<ObjectOutcome> objects;  // in schedule order
  bool operator==(const Evaluation&) const = default;
};

// Precondition: check_schedule(problem, schedule) is ok (checked; violations abort as programmer errors).
Evaluation evaluate(const SchedulingProblem& problem, const Schedule& schedule, RngStream& rng);

}  // namespace autocast::scheduler
