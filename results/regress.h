// Regression compare of two results stores. Configurations are paired on their parameters (or on
// --match keys); the seed is a repetition, not a key. With repetitions, the crash rate, the
// crash-or-near-miss rate and the not-safe rate (any class but safe, so deadlocks count) of every
// configuration and of every scenario x mode are compared with a
// one-sided Fisher exact test, Holm-corrected at alpha: only a significant rise is worse, a class
// distribution that moved without one is "changed within noise". With one repetition per side noise
// cannot be told from effect, and runs are compared class by class as before (safe < incomplete <
// near_miss < deadlock < crash, closest distance and reaction time within tolerances).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "results/report.h"
#include "results/store.h"
#include "sim/core/status.h"

namespace autocast::results {

struct RegressOptions {
  double tol_distance_m = 0.5;  // closest distance may fall by this much before it counts as worse
  double tol_reaction_s = 0.5;  // same for the reaction time
  double tol_ssm_s = 0.25;      // TTC / PET may fall by this much when a safe run turns near miss
  // Parameter defaults (flat key -> JSON value text, see canonical_params), applied to both sides
  // before configurations are compared: a baseline stored before a parameter existed still matches a
  // candidate run with that parameter at its default. The CLI fills it from scenarios::param_schema().
  std::map<std::string, std::string> param_defaults;
  // Non-empty: runs are paired on these keys only (parameter keys, plus "scenario", "mode", "seed"),
  // e.g. {"scenario", "mode", "collider_speed_kmh", "delta_s", "seed"}, so a candidate made with a
  // changed radio or planner parameter is compared with the baseline. Empty: every parameter.
  std::vector<std::string> match_keys;
  double alpha = 0.01;  // family-wise error rate of the tests (Holm)
  bool operator==(const RegressOptions&) const = default;
};

// One rate of one group: baseline and candidate events out of runs, and the one-sided test.
struct RateTest {
  int baseline_events = 0, baseline_runs = 0;
  int candidate_events = 0, candidate_runs = 0;
  double p = 1.0;                 // one-sided Fisher exact p of a rise
  std::optional<double> p_holm;   // Holm-adjusted; empty: left out of the family (cannot reach alpha)
  bool worse = false;             // p_holm <= alpha
  bool operator==(const RateTest&) const = default;
};

// The runs of one configuration (or of one scenario x mode) on both sides, and their tests.
struct GroupCompare {
  std::string label;              // "red_light single delta_s=0" (the keys that tell configurations apart)
  std::string key;                // full configuration key; empty for a scenario x mode
  std::vector<std::string> baseline_run_ids, candidate_run_ids;
  std::vector<std::optional<RunResult>> baseline, candidate;  // per run id; empty: that run failed
  std::vector<std::uint64_t> baseline_seeds, candidate_seeds;
  std::map<std::string, int> baseline_classes, candidate_classes;  // outcome name (or "failed") -> runs
  RateTest crash, crash_or_near_miss;
  RateTest not_safe;              // any class but safe: a rise in deadlocks or incomplete runs too
  bool worse = false;             // a significant rise, or candidate runs failed where the baseline's did not
  bool changed = false;           // the class counts differ (share of each class)
  std::vector<std::string> reasons;
  bool operator==(const GroupCompare&) const = default;
};

struct RegressFinding {
  std::string config;            // "scenario mode seed=N {params}"
  std::string baseline_run_id;
  std::string candidate_run_id;
  std::vector<std::string> reasons;  // e.g. "outcome safe -> crash", "closest distance 4.20 m -> 2.10 m"
  bool operator==(const RegressFinding&) const = default;
};

// One matched pair, as the table shows it.
struct RegressRow {
  std::string config;            // short: scenario, mode and the parameters that vary in the baseline
  std::string baseline_run_id;
  std::string candidate_run_id;
  std::optional<RunResult> baseline;   // empty: that run failed
  std::optional<RunResult> candidate;
  bool worse = false;
  std::vector<std::string> reasons;
  bool operator==(const RegressRow&) const = default;
};

struct RegressReport {
  std::map<std::string, int> baseline_builds;   // runs per build (build_label) of each side
  std::map<std::string, int> candidate_builds;
  // false: every matched configuration has one run per side (noise cannot be told from effect) and
  // rows/worse hold the run-by-run comparison; true: configs/cells hold the tests.
  bool statistical = false;
  double alpha = 0.01;
  int family = 0;                          // tests in the Holm family
  int left_out = 0;                        // tests whose margins cannot reach alpha (never significant)
  int matched = 0;                         // baseline configurations with a candidate of the same config
  int baseline_runs = 0, candidate_runs = 0;  // runs of the matched configurations
  std::vector<std::string> baseline_only;  // labels of configs the candidate did not run
  std::vector<std::string> candidate_only;
  std::vector<GroupCompare> configs;       // per matched configuration, in baseline order
  std::vector<GroupCompare> cells;         // per scenario x mode
  // The smallest crash rate (from 0) the first Holm step detects with 80% power, with the runs per
  // side of a configuration and of a cell (empty: not even 100%); statistical only.
  std::optional<double> detectable_config, detectable_cell;
  int runs_per_config = 0, runs_per_cell = 0;  // per side, the fewest of any matched group
  std::vector<RegressFinding> worse;
  std::vector<RegressRow> rows;            // every matched pair, in baseline order
  // Matched runs whose fingerprints differ (both recorded): behaviour moved, whether or not the outcome
  // did. Reported apart from `worse`; reasons hold "fingerprint A -> B".
  std::vector<RegressFinding> fingerprint_changed;
  int fingerprints_compared = 0;
  bool any_worse() const;
  int worse_count() const;           // worse pairs (one repetition) or groups (configurations and cells)
  int changed_within_noise() const;  // groups (configurations and cells) changed but not worse
  bool operator==(const RegressReport&) const = default;
};

// Pairs configurations on scenario, mode and params_json (canonicalised, without program_version and
// seed, with options.param_defaults filled in; or on options.match_keys): a new program version
// that changes run ids or adds parameters still lines up. Within a configuration, runs of one seed
// are one repetition (the latest of a seed wins). A candidate run that failed where the baseline
// succeeded is worse; one-repetition mode: a reaction time that disappeared is worse. Error on an
// alpha outside (0, 1) or a tolerance that is not finite and >= 0.
Expected<RegressReport> compare_stores(const StoreContents& baseline, const StoreContents& candidate,
                                       const RegressOptions& options = {});
// Opens both files (kExisting: a missing file is an Error naming it) and compares them.
Expected<RegressReport> regress_files(const std::string& baseline_path, const std::string& candidate_path,
                                      const RegressOptions& options = {});
// One-repetition mode: a table of the pairs whose class changed or that got worse (all pairs with
// all_rows). Statistical: one short line per configuration and per scenario x mode. Then the
// fingerprint changes and unmatched configurations, then a summary line.
std::string format_regress_text(const RegressReport& report, bool all_rows = false);
// Everything, every pair with both sides' full results.
std::string format_regress_json(const RegressReport& report);

}  // namespace autocast::results
