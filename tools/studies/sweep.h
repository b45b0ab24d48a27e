// The scheduler benchmark of §4.4.4 (Fig. 4.14-4.16) as a library function: for each vehicle count,
// generate instances, run every algorithm, evaluate under the channel, aggregate. The CLI
// (`autocast bench-scheduler`) only parses options and formats these rows.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "scheduler/algorithms.h"
#include "tools/studies/generator.h"

namespace autocast::scheduler {

struct SweepConfig {
  IntersectionConfig generator{};
  SchedulerOptions scheduler{};
  std::vector<int> vehicles{5, 10, 20, 40, 100, 200};
  int instances = 3;          // generated instances per vehicle count (rewards are means over them)
  int repeats = 5;            // timing repeats per instance (compute_ms is the median)
  std::uint64_t seed = 1;
  // FPTAS is skipped when it would need more DP cells than this over the interval
  // (N frames x n x (2n/eps + 1)); ~1e9 cells is ~2-5 s on one core.
  std::int64_t fptas_max_cells = 1'500'000'000;
  std::vector<int> latency_vehicles{5, 10, 20, 40};  // Fig. 4.16 panels
  bool operator==(const SweepConfig&) const = default;
};

// Scheduler keys: fptas_epsilon, fptas_max_cells, optimal_max_mdp_items, optimal_max_cells,
// instances, repeats; anything else goes to set_generator_param. Unknown keys are an Error.
Status set_sweep_param(SweepConfig& config, std::string_view key, std::string_view value);

struct SweepRow {
  int vehicles = 0;
  std::string algorithm;
  bool skipped = false;
  std::string reason;            // why skipped
  std::string method;            // Schedule::method (for optimal: which exact method)
  int instances = 0;
  double total_reward = 0.0;     // mean scheduled reward (sum of y over sent objects; Fig. 4.14 top)
  double expected_reward = 0.0;  // mean sum of y * p
  double delivered_reward = 0.0; // mean sampled delivered reward
  double reward_ratio = 0.0;     // delivered / scheduled, pooled over instances (Fig. 4.14 bottom)
  double demand_ratio = 0.0;     // delivered / all reward on offer, pooled over instances
  double objects_sent = 0.0;     // mean
  double sent_bytes = 0.0;       // mean bytes scheduled per interval (sent_bytes / objects_sent = mean object size)
  double compute_ms = 0.0;       // median over instances x repeats (Fig. 4.15)
  double compute_ms_max = 0.0;
  double upper_bound = 0.0;      // mean certified upper bound on the optimal expected reward (0: not computed)
  double objects_per_vehicle = 0.0;
  double useful_object_share = 0.0;  // mean share of objects with at least one interested receiver (y > 0)
  double useful_pair_share = 0.0;    // mean share of (object, other vehicle) pairs with y > 0: useful (sender, receiver, object) triples
  double demand_reward = 0.0;    // mean reward on offer
  bool operator==(const SweepRow&) const = default;
};

// One scheduled object of the Fig. 4.16 scatter (first instance of each latency vehicle count).
struct LatencyPoint {
  int vehicles = 0;
  std::string algorithm;
  double latency_ms = 0.0;
  double normalized_reward = 0.0;
  double scheduled_reward = 0.0;
  double delivered_reward = 0.0;
  bool operator==(const LatencyPoint&) const = default;
};

struct SweepResult {
  std::vector<SweepRow> rows;  // vehicles x kAllAlgorithms (optimal, fptas, greedy, agnostic, round_robin)
  std::vector<LatencyPoint> latency;
};

// `progress` (optional) is called after each row.
Expected<SweepResult> run_sweep(const SweepConfig& config, const std::function<void(const SweepRow&)>& progress = {});

}  // namespace autocast::scheduler
