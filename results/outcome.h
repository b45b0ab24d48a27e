// The outcome of one run: crash / near-miss / deadlock / safe passage (chapter 4, Fig. 4.9) and the
// figures the later stages add (reaction time, awareness, reward ratio, ...). Plain values that the
// store writes and the report and regression read.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "results/ssm.h"
#include "results/cp_metrics.h"
#include "results/env_awareness.h"
#include "sim/core/status.h"

namespace autocast::results {

// Declared in severity order: a larger value is a worse outcome (regression compares with <). An
// incomplete run (the ego never got through, nothing else happened) is worse than safe passage and
// better than a near miss.
enum class Outcome { kSafe = 0, kIncomplete = 1, kNearMiss = 2, kDeadlock = 3, kCrash = 4 };
inline constexpr Outcome kAllOutcomes[] = {Outcome::kSafe, Outcome::kIncomplete, Outcome::kNearMiss,
                                           Outcome::kDeadlock, Outcome::kCrash};

const char* outcome_name(Outcome o);  // "safe", "incomplete", "near_miss", "deadlock", "crash"
Expected<Outcome> parse_outcome(std::string_view name);      // inverse of outcome_name
inline int severity(Outcome o) { return static_cast<int>(o); }

// Where the ego first learned of the collider: its own LiDAR or an object shared over V2X.
enum class AwarenessSource { kOwn, kShared };
const char* awareness_source_name(AwarenessSource s);        // "own", "shared"
Expected<AwarenessSource> parse_awareness_source(std::string_view name);

// The plausibility defence's decisions at the ego (defense.plausibility, table `defense`): received
// objects it decided on, counted once per decision interval each (objects its own sensor tracks are
// not counted), split into forged ones (a phantom or a shifted object of an attacker) and honest ones.
struct DefenseCounts {
  long long malicious = 0;
  long long malicious_rejected = 0;
  long long honest = 0;
  long long honest_rejected = 0;
  bool operator==(const DefenseCounts&) const = default;
};

struct RunResult {
  Outcome outcome = Outcome::kSafe;
  // Smallest box-to-box distance ego<->collider over the run; +inf when the two never coexisted.
  double closest_distance_m = std::numeric_limits<double>::infinity();
  std::optional<double> crash_time_s;           // first contact that counts as a crash
  // Surrogate safety measures over the ego-collider pairs (results/ssm.h); +inf / 0 when the pair
  // never was on a collision course / never shared space.
  double min_ttc_s = std::numeric_limits<double>::infinity();
  double pet_s = std::numeric_limits<double>::infinity();
  double max_drac_mps2 = 0.0;
  double closest_in_conflict_m = std::numeric_limits<double>::infinity();

  // Filled by later stages (planner, control/data plane); empty when the mode has no such figure.
  std::optional<double> reaction_time_s;        // awareness of the collider to the last moment to brake
  std::optional<double> aware_own_s;            // first time the ego's own sensors saw the collider
  std::optional<double> aware_shared_s;         // first time a shared object of the collider arrived
  std::optional<AwarenessSource> awareness_source;  // which of the two came first
  std::optional<double> reward_ratio;           // delivered reward / reward of everything requested (chapter 4)
  std::optional<double> delivered_scheduled_ratio;  // delivered reward / scheduled reward
  std::optional<double> object_loss_rate;       // scheduled object transmissions lost by the channel
  std::optional<double> scheduled_latency_ms;   // mean decision-to-delivery time of delivered objects
  std::optional<double> staleness_ms;           // mean age of shared objects when fused
  // Hash of what happened (results/fingerprint.h): actor trajectories and delivered objects. A change
  // that moves behaviour without changing the outcome changes it. "" when not recorded.
  std::string fingerprint;
  std::optional<DefenseCounts> defense;         // with defense.plausibility only
  std::optional<AwarenessRatio> awareness_ratio;  // modes single/autocast/oracle with equipped vehicles
  std::optional<CollectivePerception> collective_perception;  // the same runs (results/cp_metrics.h)
  std::optional<CpmFigures> cpm;               // mode cpm: the CPMs generated (results/cp_metrics.h)

  bool operator==(const RunResult&) const = default;
};

// The outcome rule, worst first (surrogate-safety thresholds from FHWA's SSAM, report
// FHWA-HRT-08-051, which flags conflicts at TTC <= 1.5 s and PET <= 5 s; we take PET <= 1.5 s so
// one threshold means one margin, and the chapter's 2 m for distance):
//   crash       the ego's box touched a collider's;
//   deadlock    ego and a collider it blocks (or that blocks it) both stopped without progress and the
//               ego never cleared the conflict area;
//   near_miss   min TTC <= ttc_s, or PET <= pet_s, or closer than near_miss_m while both boxes were in
//               the conflict area (passing in their own lanes is not);
//   safe        the ego cleared the conflict area (reached its goal distance);
//   incomplete  none of these: the run ended first (a timeout, an ego that waits for ever).
struct ClassifyParams {
  double near_miss_m = 2.0;  // chapter 4: "within 2m of each other"
  double ttc_s = 1.5;        // SSAM's TTC threshold
  double pet_s = 1.5;
  bool operator==(const ClassifyParams&) const = default;
};
struct ClassifyInput {
  bool crashed = false;
  bool deadlocked = false;   // stopped and blocking for the deadlock time (see Metrics)
  bool ego_cleared = false;  // the ego got past the conflict area to its goal distance
  SsmSummary ssm;             // TTC, PET and the in-conflict distance decide a near miss
};
Outcome classify(const ClassifyInput& in, const ClassifyParams& params = {});

}  // namespace autocast::results
