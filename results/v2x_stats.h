// Outcome bookkeeping of the V2X planes over a run (mode autocast): what the RSU knew was useful,
// what it scheduled and what arrived, and how old the shared objects the ego's planner got were.
#pragma once

#include <optional>

#include "results/outcome.h"

namespace autocast::results {

struct V2xStats {
  double requested_reward = 0.0;   // every (object, interested receiver) the RSU knew of
  double scheduled_reward = 0.0;
  double delivered_reward = 0.0;
  long long intended = 0;          // (object, interested receiver) pairs scheduled
  long long delivered = 0;
  double latency_ms_sum = 0.0;     // scheduled latency of delivered objects
  long long fused = 0;             // shared tracks handed to the ego's planner
  double staleness_ms_sum = 0.0;
  std::optional<DefenseCounts> defense;  // the plausibility check's decisions, when it runs

  // Reward ratio (chapter 4: "the percentage of the object reward [that] is received", of everything
  // the RSU knew was useful, so bandwidth limits show, Fig. 4.14), delivered over scheduled reward,
  // object loss, mean scheduled latency; with `sharing` false only the staleness.
  void fill(RunResult& result, bool sharing) const;
  bool operator==(const V2xStats&) const = default;
};

}  // namespace autocast::results
