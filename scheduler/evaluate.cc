#include "scheduler/evaluate.h"

#include <algorithm>

namespace autocast::scheduler {

Evaluation evaluate(const SchedulingProblem& problem, const Schedule& schedule, RngStream& rng) {
  const Status st = check_schedule(problem, schedule);
  AC_CHECK_MSG(st.ok(), st.ok() ? std::string() : st.error().message);
  Evaluation ev;
  // Normalisation of Fig. 4.16: the largest y/s over every object of the instance.
  double max_density = 0.0;
  for (const SchedObject& o : problem.objects) {
    double y = 0.0;
    for (const Interest& in : o.interests) y += in.reward;
    ev.demand_reward += y;
    max_density = std::max(max_density, y / static_cast<double>(o.size_bytes));
  }
  const std::vector<TxTiming> timing = schedule_timing(problem, schedule);
  for (const TxTiming& t : timing) {
    const SchedObject& o = problem.objects[t.object];
    ObjectOutcome out{t.object, t.frame, t.end, 0.0, 0.0, 0.0};
    for (const Interest& in : o.interests) {
      const double p = problem.p_ij(o.owner, in.receiver);
      out.scheduled_reward += in.reward;
      ev.expected_reward += in.reward * p;
      if (rng.bernoulli(p)) out.delivered_reward += in.reward;
    }
    out.normalized_reward = max_density > 0.0 ? out.scheduled_reward / static_cast<double>(o.size_bytes) / max_density : 0.0;
    ev.scheduled_reward += out.scheduled_reward;
    ev.delivered_reward += out.delivered_reward;
    ev.objects.push_back(out);
  }
  ev.objects_sent = static_cast<int>(timing.size());
  if (ev.scheduled_reward > 0.0) ev.reward_ratio = ev.delivered_reward / ev.scheduled_reward;
  if (ev.demand_reward > 0.0) ev.demand_ratio = ev.delivered_reward / ev.demand_reward;
  return ev;
}

}  // namespace autocast::scheduler
