// `autocast runs | report | regress | merge`: read, compare and combine results stores.
// Errors print one line on stderr and exit 2; `regress` exits 1 when a configuration got significantly worse
// (or, with one repetition per side, any did) or the candidate lacks baseline configurations.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "results/regress.h"
#include "results/report.h"
#include "results/store.h"
#include "scenarios/params.h"
#include "tools/cli_util.h"
#include "tools/commands.h"
#include "tools/sweep_plan.h"

namespace autocast::tools {
namespace {

nlohmann::json opt_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

void cmd_runs(const std::string& db, bool json) {
  auto store = take(results::Store::open(db, results::Store::Mode::kExisting));
  const auto contents = take(results::load_contents(store));
  std::map<std::string, const results::RunResult*> by_id;
  for (const auto& o : contents.outcomes) by_id[o.run.run_id] = &o.result;
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& r : contents.runs) {
      nlohmann::json j = {{"run_id", r.run_id}, {"scenario", r.scenario}, {"mode", r.mode}, {"seed", r.seed},
                          {"program_version", r.program_version}, {"build", results::build_label(r.build)},
                          {"status", results::run_status_name(r.status)},
                          {"error", r.error}, {"wall_s", r.wall_s}, {"sim_s", r.sim_s}};
      const auto params = nlohmann::json::parse(r.params_json, nullptr, false);
      j["params"] = params.is_discarded() ? nlohmann::json(r.params_json) : params;
      const auto it = by_id.find(r.run_id);
      if (it != by_id.end()) {
        const results::RunResult& res = *it->second;
        j["outcome"] = results::outcome_name(res.outcome);
        j["closest_distance_m"] = std::isfinite(res.closest_distance_m) ? nlohmann::json(res.closest_distance_m)
                                                                         : nlohmann::json(nullptr);
        const auto finite = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
        j["closest_in_conflict_m"] = finite(res.closest_in_conflict_m);
        j["min_ttc_s"] = finite(res.min_ttc_s);
        j["pet_s"] = finite(res.pet_s);
        j["max_drac_mps2"] = res.max_drac_mps2;
        j["crash_time_s"] = opt_json(res.crash_time_s);
        j["reaction_time_s"] = opt_json(res.reaction_time_s);
        j["reward_ratio"] = opt_json(res.reward_ratio);
      } else {
        j["outcome"] = nullptr;
      }
      out.push_back(std::move(j));
    }
    std::cout << out.dump(2) << "\n";
    return;
  }
  std::printf("%-18s %-20s %-9s %-7s %-10s %10s %9s %8s  %-18s  %s\n", "run_id", "scenario", "mode", "status",
              "outcome", "closest_m", "react_s", "wall_s", "build", "params");
  for (const auto& r : contents.runs) {
    const auto it = by_id.find(r.run_id);
    std::string outcome = "-";
    char closest[32] = "-", react[32] = "-";
    if (it != by_id.end()) {
      outcome = results::outcome_name(it->second->outcome);
      if (std::isfinite(it->second->closest_distance_m))
        std::snprintf(closest, sizeof closest, "%.2f", it->second->closest_distance_m);
      if (it->second->reaction_time_s) std::snprintf(react, sizeof react, "%.2f", *it->second->reaction_time_s);
    }
    std::printf("%-18s %-20s %-9s %-7s %-10s %10s %9s %8.2f  %-18s  %s%s\n", r.run_id.c_str(), r.scenario.c_str(),
                r.mode.c_str(), results::run_status_name(r.status), outcome.c_str(), closest, react, r.wall_s,
                results::build_label(r.build).c_str(), r.params_json.c_str(),
                r.error.empty() ? "" : ("  error: " + r.error).c_str());
  }
  std::printf("%zu runs\n", contents.runs.size());
}

// Every parameter's default as the JSON value text a run's params_json holds (scenarios::Params::to_json):
// a baseline stored before a parameter existed matches a candidate run that has it at its default.
std::map<std::string, std::string> param_defaults() {
  std::map<std::string, std::string> out;
  for (const auto& spec : scenarios::param_schema()) {
    const std::string text = scenarios::param_to_string(spec.default_value);
    out[spec.key] = std::holds_alternative<std::string>(spec.default_value) ? nlohmann::json(text).dump() : text;
  }
  return out;
}

// --by keys: scenario, mode, seed or a parameter of the schema; an unknown key is bad input.
void cmd_report(const std::string& db, const std::string& out_dir, const std::vector<std::string>& by, bool json) {
  for (const auto& k : by)
    if (k != "scenario" && k != "mode" && k != "seed" && !scenarios::find_param(k))
      fail("report", "--by " + k + ": unknown key (expected scenario, mode, seed or a parameter `autocast scenarios` lists)");
  auto store = take(results::Store::open(db, results::Store::Mode::kExisting));
  const auto contents = take(results::load_contents(store));
  const auto report = take(results::build_report(contents, {by, param_defaults()}));
  std::cout << (json ? results::format_report_json(report) : results::format_report_text(report));
  if (out_dir.empty()) return;
  std::cout << std::flush;  // the plot script shares stdout
  const auto files = take(results::write_report_files(report, contents, out_dir));
  // With --json stdout is the JSON alone: the file list goes to stderr.
  std::ostream& list = json ? std::cerr : std::cout;
  list << "\nwrote";
  for (const auto& f : files.csvs) list << " " << f;
  for (const auto& f : files.pngs) list << " " << f;
  list << "\n";
  if (!files.plot_note.empty()) std::cerr << "autocast: " << files.plot_note << "\n";
}

void cmd_regress(const std::string& baseline, const std::string& candidate, results::RegressOptions opt,
                 bool strict_fingerprints, bool json, bool all_rows, bool allow_missing) {
  // Checked before the files are read: NaN passes CLI11's range check and would turn a check off.
  if (!(opt.alpha > 0.0 && opt.alpha < 1.0))
    fail("regress", "--alpha = " + std::to_string(opt.alpha) + ": expected a number in (0, 1), e.g. 0.01");
  for (const auto& [name, v] : {std::pair{"--tol-distance-m", opt.tol_distance_m}, std::pair{"--tol-reaction-s", opt.tol_reaction_s},
                                std::pair{"--tol-ssm-s", opt.tol_ssm_s}})
    if (!std::isfinite(v)) fail("regress", std::string(name) + " = " + std::to_string(v) + ": expected a finite number >= 0");
  opt.param_defaults = param_defaults();
  const auto rep = take(results::regress_files(baseline, candidate, opt));
  std::cout << (json ? results::format_regress_json(rep) : results::format_regress_text(rep, all_rows));
  // Nothing compared is no pass.
  if (rep.matched == 0)
    fail("regress", "no candidate run matches a baseline configuration" +
                        std::string(opt.match_keys.empty() ? " (pair on fewer keys with --match, e.g. "
                                                             "scenario,mode,collider_speed_kmh,delta_s)"
                                                           : ""));
  // A configuration the candidate lacks was not compared: no pass unless a partial check was asked for.
  if (!rep.baseline_only.empty() && !allow_missing)
    fail("regress", std::to_string(rep.baseline_only.size()) + " of " +
                        std::to_string(rep.baseline_only.size() + static_cast<std::size_t>(rep.matched)) +
                        " baseline configurations missing in the candidate (--allow-missing for a partial check)", 1);
  if (rep.any_worse() || (strict_fingerprints && !rep.fingerprint_changed.empty())) throw CLI::RuntimeError(1);
}

// With a sweep file, every input must hold only runs of that sweep's expansion: a shard database of
// another sweep is refused before the output is touched.
void cmd_merge(const std::string& out, const std::vector<std::string>& inputs, const std::string& sweep,
               const std::vector<std::string>& sets) {
  if (!sweep.empty()) {
    const auto plan = take(plan_sweep(sweep, sets));
    const std::set<std::string> ids(plan.ids.begin(), plan.ids.end());
    for (const auto& in : inputs) {
      auto store = results::Store::open(in, results::Store::Mode::kReadOnly);
      if (!store) fail("merge", store.error());
      if (auto st = check_runs_belong(*store, in, ids, sweep + (sets.empty() ? "" : " (with its --set values)")); !st)
        fail("merge", st.error());
    }
  }
  const auto stats = take(results::Store::merge_into(out, inputs));
  std::cout << "merged " << stats.inputs << " databases (" << stats.runs_read << " runs read) into " << out << ": "
            << stats.runs_written << " runs\n";
}

}  // namespace

void add_results_commands(CLI::App& app) {
  struct Options {
    std::string db, out_dir, baseline, candidate, merge_out;
    std::vector<std::string> merge_in, merge_sets;
    std::string merge_sweep;
    bool json = false;
    bool strict_fingerprints = false;
    bool all_rows = false;
    bool allow_missing = false;
    std::vector<std::string> by;
    results::RegressOptions regress;
  };
  auto o = std::make_shared<Options>();  // shared: CLI11 callbacks outlive this function

  auto* runs = app.add_subcommand("runs", "List the runs stored in a results database");
  runs->add_option("--db", o->db, "results database (SQLite)")->required();
  runs->add_flag("--json", o->json, "print a JSON array instead of a table");
  runs->callback([o] { cmd_runs(o->db, o->json); });

  auto* report = app.add_subcommand("report", "Outcome table (Fig. 4.9), reaction time and closest distance by "
                                              "collider speed (Fig. 4.10), channel studies; CSV and PNG with --out");
  report->add_option("--db", o->db, "results database (SQLite)")->required();
  report->add_option("--out", o->out_dir, "directory for CSVs and PNG plots");
  report->add_option("--by", o->by,
                     "group the share table by these keys (comma list of scenario, mode, seed and parameters); "
                     "default scenario,mode")
      ->delimiter(',');
  report->add_flag("--json", o->json,
                   "print JSON: per group and class share, ci95_low, ci95_high, n; configurations; speed statistics");
  report->callback([o] { cmd_report(o->db, o->out_dir, o->by, o->json); });

  auto* regress = app.add_subcommand("regress", "Compare a candidate results database with a baseline: exact tests "
                                                "over repetitions; exit 1 on a significant worsening or missing configurations");
  regress->add_option("--baseline", o->baseline, "baseline results database")->required();
  regress->add_option("--candidate", o->candidate, "candidate results database")->required();
  regress->add_option("--tol-distance-m", o->regress.tol_distance_m, "allowed fall of the closest distance (m)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  regress->add_option("--tol-reaction-s", o->regress.tol_reaction_s, "allowed fall of the reaction time (s)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  regress->add_option("--match", o->regress.match_keys,
                      "pair configurations on these keys only (comma list of parameters and scenario, mode); the seed is a "
                      "repetition, unless listed here (then runs pair seed by seed)")
      ->delimiter(',');
  regress->add_flag("--fail-on-fingerprint", o->strict_fingerprints,
                    "also exit 1 when a matched run's fingerprint changed (behaviour moved; same binary and CPU "
                    "give the same fingerprint)");
  regress->add_option("--tol-ssm-s", o->regress.tol_ssm_s, "allowed fall of min TTC / PET when safe turns near miss (s)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  regress->add_flag("--json", o->json, "print every matched pair with both sides' full results as JSON");
  regress->add_flag("--all", o->all_rows, "list every matched pair, not only those whose class changed or got worse");
  regress->add_option("--alpha", o->regress.alpha,
                      "family-wise error rate of the rate tests (Holm over configurations and scenario x mode)")
      ->capture_default_str();
  regress->add_flag("--allow-missing", o->allow_missing,
                    "pass although baseline configurations are missing in the candidate (a partial check)");
  regress->callback([o] {
    cmd_regress(o->baseline, o->candidate, o->regress, o->strict_fingerprints, o->json, o->all_rows, o->allow_missing);
  });

  auto* merge = app.add_subcommand("merge", "Combine shard databases into one, without duplicate runs");
  merge->add_option("out", o->merge_out, "output database (created if missing)")->required();
  merge->add_option("inputs", o->merge_in, "input databases")->required();
  merge->add_option("--sweep", o->merge_sweep,
                    "refuse an input holding a run this sweep file does not expand to (a shard of another sweep)");
  merge->add_option("--set", o->merge_sets, "--sweep: the --set lines the sweep ran with")->needs("--sweep");
  merge->callback([o] { cmd_merge(o->merge_out, o->merge_in, o->merge_sweep, o->merge_sets); });
}

}  // namespace autocast::tools
