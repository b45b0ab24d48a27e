// Reports over a results store: the outcome table per scenario x mode (chapter 4, Fig. 4.9),
// reaction time and closest distance by collider speed (Fig. 4.10), and for channel studies the
// crash / near-miss rate and reward ratio against each radio parameter that varies. As text,
// CSV, and PNG plots drawn by results/plots/report.py (python3 + matplotlib, Agg backend).
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "results/channel_need.h"
#include "results/stats.h"
#include "results/store.h"
#include "sim/core/status.h"

namespace autocast::results {

// Every run of a store with its outcome where it has one (the input of reports and regression).
struct StoreContents {
  std::vector<RunRecord> runs;       // all runs, failed ones too, in insertion order
  std::vector<OutcomeRow> outcomes;  // runs with an outcome
  bool operator==(const StoreContents&) const = default;
};
Expected<StoreContents> load_contents(const Store& store);

// The build of a run as shown to users: its RunRecord::build, "unknown" for "" (stored before
// builds were recorded).
std::string build_label(const std::string& build);
// Runs per build label, e.g. {"3f73eb4a1b2c": 12, "unknown": 3}.
std::map<std::string, int> count_builds(const std::vector<RunRecord>& runs);
// "build 3f73eb4a1b2c (12 runs)", "builds 3f73eb4a1b2c (12 runs), unknown (3 runs)", "no runs".
std::string format_builds(const std::map<std::string, int>& builds);

struct OutcomeCounts {
  std::string scenario;
  std::string mode;
  int runs = 0;        // runs with an outcome
  int crash = 0;
  int near_miss = 0;
  int deadlock = 0;
  int safe = 0;
  int incomplete = 0;  // the run ended before the ego got through
  std::set<std::string> builds;  // build labels of its runs
  double fraction(Outcome o) const;  // 0 when runs == 0
  bool operator==(const OutcomeCounts&) const = default;
};

// Fig. 4.10: one row per scenario x mode x collider speed (params key collider_speed_kmh).
struct SpeedStats {
  std::string scenario;
  std::string mode;
  double collider_speed_kmh = 0.0;
  int runs = 0;
  int with_reaction = 0;                  // runs that have a reaction time
  std::optional<double> reaction_mean_s;  // over runs with a reaction time
  std::optional<double> reaction_min_s;
  std::optional<double> reaction_max_s;
  int with_closest = 0;                   // runs where ego and collider coexisted
  std::optional<double> closest_mean_m;
  std::optional<double> closest_min_m;
  int with_ttc = 0;                       // runs on a collision course at some time (finite TTC)
  std::optional<double> ttc_min_s;
  int with_pet = 0;                       // runs whose paths shared a conflict area
  std::optional<double> pet_mean_s;
  std::optional<Interval> reaction_ci95;  // t interval of the mean (2 runs or more)
  std::optional<Interval> closest_ci95;
  bool operator==(const SpeedStats&) const = default;
};

// One class's share of a group's runs with its 95% Wilson interval.
struct ClassShare {
  std::string outcome;  // outcome_name
  int k = 0;            // runs of this class
  int n = 0;            // runs of the group
  double share = 0.0;
  Interval ci95;
  bool operator==(const ClassShare&) const = default;
};

// The runs of one group (scenario x mode, or the values of the --by keys) over all their
// configurations and repetitions.
struct GroupShares {
  std::vector<std::pair<std::string, std::string>> keys;  // key -> value, in --by order
  int runs = 0;
  int configurations = 0;
  std::vector<ClassShare> classes;  // crash, near_miss, deadlock, incomplete, safe
  bool operator==(const GroupShares&) const = default;
};

// A configuration's class distribution over its repetitions (seeds).
struct ConfigDistribution {
  std::string label;                 // scenario, mode and the parameters that tell configurations apart
  int runs = 0;
  std::map<std::string, int> classes;  // outcome name -> runs
  bool operator==(const ConfigDistribution&) const = default;
};

// The widest class interval of the groups, and the repetitions per configuration that would bring
// every interval under +-target points at the observed shares.
struct RepetitionNeed {
  std::string group;                 // its label
  std::string outcome;
  double half_width = 0.0;           // of the widest interval now
  int repetitions = 0;               // per configuration now (the most common count)
  double target = 0.05;
  std::optional<int> needed;         // repetitions per configuration; empty beyond the search
  bool operator==(const RepetitionNeed&) const = default;
};

// Channel studies: one row per varying radio.* parameter x value x scenario x mode.
struct ChannelPoint {
  std::string param;                 // e.g. radio.bandwidth_mbps
  std::string value;                 // as written
  std::optional<double> numeric;     // when the value is a number
  std::string scenario;
  std::string mode;
  int runs = 0;
  double crash_rate = 0.0;
  double near_miss_rate = 0.0;
  std::optional<double> reward_ratio_mean;               // delivered / requested reward
  std::optional<double> delivered_scheduled_mean;        // delivered / scheduled reward
  std::optional<double> object_loss_mean;                // scheduled (object, receiver) pairs lost
  bool operator==(const ChannelPoint&) const = default;
};

// The channel-outcome study: crash and near-miss rate per data-plane rate x MAC (radio.rate_mbps x
// radio.mac), when the rate varies. Answers "from which rate on does AutoCast stop crashing".
struct RateMacPoint {
  std::string scenario;
  std::string mode;
  std::string mac;
  double rate_mbps = 0.0;
  int runs = 0;
  int crashes = 0;
  int near_misses = 0;
  double crash_rate() const { return runs ? static_cast<double>(crashes) / runs : 0.0; }
  double near_miss_rate() const { return runs ? static_cast<double>(near_misses) / runs : 0.0; }
  bool operator==(const RateMacPoint&) const = default;
};

// Per scenario x mode x MAC: the lowest studied rate at which, and at every higher studied rate, no
// run crashed. Monotone on purpose: a crash-free low rate between crashing higher ones is noise of a
// small grid, not a threshold. nullopt: the highest rate studied still crashes.
struct ZeroCrashRate {
  std::string scenario;
  std::string mode;
  std::string mac;
  std::optional<double> rate_mbps;
  bool operator==(const ZeroCrashRate&) const = default;
};

// Attack studies (attack.*, defense.*): outcomes per attack kind x defence x scenario ("all" for the
// scenarios together), with the defence's decisions summed over the group's runs.
struct AttackRow {
  std::string kind;                  // attack.kind ("none" when unset)
  bool defense = false;              // defense.plausibility
  std::string scenario;              // or "all"
  OutcomeCounts outcomes;            // scenario and mode left empty
  DefenseCounts decisions;           // summed over runs that recorded them
  std::optional<double> detection_rate() const;   // malicious_rejected / malicious
  std::optional<double> false_rejection() const;  // honest_rejected / honest
  bool operator==(const AttackRow&) const = default;
};

// Environmental awareness ratio (results/env_awareness.h): mean over the runs of a scenario x mode x
// penetration that recorded one.
struct AwarenessRow {
  std::string scenario;
  std::string mode;
  double penetration = 1.0;      // params key penetration (1 when unset)
  double radius_m = 100.0;
  int runs = 0;
  double own_mean = 0.0;         // own sensors
  double combined_mean = 0.0;    // own sensors or received objects
  // Collective-perception figures (results/cp_metrics.h), means over the runs that have them.
  int cp_runs = 0;
  double aoi_mean_ms = 0.0;
  double cbr_mean = 0.0;
  double objects_per_vehicle_s = 0.0;
  double conflicts = 0.0;    // per run
  std::vector<PrrDistanceBin> prr;  // pooled over the runs (intended and received summed per bin)
  // ETSI CPM figures (mode cpm, results/cp_metrics.h CpmFigures), means over the runs that have them.
  int cpm_runs = 0;
  double cpm_messages_per_vehicle_s = 0.0;
  double cpm_objects_per_message = 0.0;
  double cpm_bytes_per_vehicle_s = 0.0;
  std::vector<std::int64_t> cpm_objects_histogram;  // pooled: [k] = CPMs with k objects
  bool operator==(const AwarenessRow&) const = default;
};

struct Report {
  int runs_total = 0;
  int runs_failed = 0;
  std::map<std::string, int> builds;     // runs per build label (all runs, failed ones too)
  std::vector<OutcomeCounts> outcomes;   // sorted by scenario, then mode (none, single, autocast, oracle, others)
  std::vector<SpeedStats> by_speed;      // sorted by scenario, mode, speed
  std::vector<std::string> radio_params; // radio.* keys taking more than one value
  std::vector<ChannelPoint> channel;     // sorted by param, value (numeric order when numeric), scenario, mode
  std::vector<AttackRow> attacks;        // when any run has an attack or the defence; by kind, defence, scenario
  std::vector<RateMacPoint> rate_mac;    // when radio.rate_mbps varies; by scenario, mode, mac, rate
  std::vector<ZeroCrashRate> zero_crash; // one per scenario x mode x mac of rate_mac
  std::vector<AwarenessRow> awareness;   // by scenario, mode, penetration
  std::vector<std::string> by;           // grouping keys of `groups`
  std::vector<GroupShares> groups;       // class shares with intervals per group
  std::vector<ConfigDistribution> configs;  // per configuration (sorted like outcomes, then label)
  int max_repetitions = 0;               // the most runs of any configuration
  std::optional<RepetitionNeed> repetition_need;
  // When radio.rate_mbps varies for AutoCast: per scenario x MAC x load, the rate it needs (results/channel_need.h).
  std::vector<ChannelNeed> channel_need;
  double alpha = 0.05;                   // the level channel_need used
  bool operator==(const Report&) const = default;
};

struct ReportGrouping {
  // Keys of the share table: "scenario", "mode", "seed" or parameter keys (flat, e.g.
  // radio.rate_mbps). Empty: scenario, mode.
  std::vector<std::string> by;
  // A key missing from a run's parameters takes this value (flat key -> JSON value text, as
  // RegressOptions::param_defaults); else "-".
  std::map<std::string, std::string> param_defaults;
  // One-sided level of channel_need's Fisher tests.
  double alpha = 0.05;
};

// Error when a run's params_json cannot be read (names the run id).
Expected<Report> build_report(const StoreContents& contents, const ReportGrouping& grouping = {});
// Fills the channel_need rows' reasons from the store's schedules, deliveries and series (the
// contents' runs at each row's reference rate).
Status explain_report(const Store& store, const StoreContents& contents, Report& report);
std::string format_report_text(const Report& report);
// One object per group with, per class, share, ci95_low, ci95_high, n (and k); the configurations'
// distributions, the speed statistics with intervals and the repetition need.
std::string format_report_json(const Report& report);

// The python interpreter for our scripts: `preferred` when given, else the first of $AUTOCAST_PYTHON
// (if set), python3 on PATH and /usr/bin/python3 that can import `module` (empty: that runs at all).
// A pyenv or venv python3 first on PATH often lacks matplotlib while Debian's /usr/bin/python3 has
// python3-matplotlib. The Error lists what was tried, e.g. "no python with matplotlib found (tried
// python3, /usr/bin/python3; install python3-matplotlib or set AUTOCAST_PYTHON)".
Expected<std::string> find_python(const std::string& module = "matplotlib", const std::string& preferred = "");

// A string quoted for /bin/sh: 'it'\''s'.
std::string shell_quote(const std::string& s);

struct ReportOptions {
  // Empty: find_python("matplotlib").
  std::string python;
  // Empty: $AUTOCAST_REPORT_SCRIPT if set, else results/plots/report.py of the source tree.
  std::string plot_script;
  bool plots = true;  // false: CSVs only
};

struct ReportFiles {
  std::vector<std::string> csvs;   // outcomes.csv, groups.csv, by_speed.csv, channel.csv, rate_mac.csv, channel_need.csv, runs.csv
  std::vector<std::string> pngs;   // what the plot script wrote
  std::string plot_note;           // why plots were skipped ("" when drawn)
};

// Writes the CSVs into out_dir (created if missing) and, when python3 with matplotlib is there,
// the PNGs. Missing python/matplotlib is not an error (plot_note says so); a failing script is.
Expected<ReportFiles> write_report_files(const Report& report, const StoreContents& contents,
                                         const std::string& out_dir, const ReportOptions& options = {});

}  // namespace autocast::results
