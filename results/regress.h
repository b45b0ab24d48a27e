// Regression compare of two results stores: match runs by configuration and list every one whose
// outcome got worse (safe < incomplete < near_miss < deadlock < crash), whose closest distance fell or
// whose reaction time fell by more than a tolerance. The CLI exits 1 when any is worse, 0 otherwise.
#pragma once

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
  bool operator==(const RegressOptions&) const = default;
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
  int matched = 0;                         // baseline runs with a candidate of the same config
  std::vector<std::string> baseline_only;  // configs the candidate did not run (listed, not failures)
  std::vector<std::string> candidate_only;
  std::vector<RegressFinding> worse;
  std::vector<RegressRow> rows;            // every matched pair, in baseline order
  // Matched runs whose fingerprints differ (both recorded): behaviour moved, whether or not the outcome
  // did. Reported apart from `worse`; reasons hold "fingerprint A -> B".
  std::vector<RegressFinding> fingerprint_changed;
  int fingerprints_compared = 0;
  bool any_worse() const { return !worse.empty(); }
  bool operator==(const RegressReport&) const = default;
};

// Matches a baseline run to a candidate run with the same run_id, else with the same scenario,
// mode, seed and params_json (canonicalised, without a program_version key, with options.param_defaults
// filled in): a new program version that changes run ids or adds parameters still lines up. A candidate run that failed where the baseline succeeded is
// worse; a reaction time that disappeared (the ego never became aware) is worse.
Expected<RegressReport> compare_stores(const StoreContents& baseline, const StoreContents& candidate,
                                       const RegressOptions& options = {});
// Opens both files (kExisting: a missing file is an Error naming it) and compares them.
Expected<RegressReport> regress_files(const std::string& baseline_path, const std::string& candidate_path,
                                      const RegressOptions& options = {});
// A table of the pairs whose class changed or that got worse (all pairs with all_rows), then the
// fingerprint changes and unmatched configurations, then a summary line.
std::string format_regress_text(const RegressReport& report, bool all_rows = false);
// Everything, every pair with both sides' full results.
std::string format_regress_json(const RegressReport& report);

}  // namespace autocast::results
