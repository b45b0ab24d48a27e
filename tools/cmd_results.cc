// `autocast runs | report | regress | merge`: read, compare and combine results stores.
// Errors print one line on stderr and exit 2; `regress` exits 1 when a configuration got significantly worse
// (or, with one repetition per side, any did) or the candidate lacks baseline configurations.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "results/params.h"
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

// The parameters whose values differ between `runs` (a key some runs lack counts as differing), in
// key order: what tells the runs of one listing apart. Unreadable params_json counts as no keys.
std::vector<std::string> differing_keys(const std::vector<std::map<std::string, results::ParamValue>>& params) {
  std::set<std::string> keys;
  for (const auto& p : params)
    for (const auto& [k, v] : p) keys.insert(k);
  const auto value = [](const std::map<std::string, results::ParamValue>& p, const std::string& k) {
    const auto it = p.find(k);
    return it == p.end() ? std::optional<results::ParamValue>() : std::optional<results::ParamValue>(it->second);
  };
  std::vector<std::string> out;
  for (const auto& k : keys)
    if (std::any_of(params.begin(), params.end(), [&](const auto& p) { return value(p, k) != value(params.front(), k); }))
      out.push_back(k);
  return out;
}

// "collider_speed_kmh=20 delta_s=0.5" (a key the run lacks: "key=-"), "-" when no key differs.
std::string label_of(const std::map<std::string, results::ParamValue>& params, const std::vector<std::string>& keys) {
  std::string out;
  for (const auto& k : keys) {
    const auto it = params.find(k);
    out += (out.empty() ? "" : " ") + k + "=" + (it == params.end() ? std::string("-") : it->second.text);
  }
  return out.empty() ? "-" : out;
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

// The repetitions (seeds) of each configuration, configurations in first-seen order: a key is the
// scenario, the mode and the parameters without the seed (as regress pairs them).
struct Configuration {
  std::vector<std::size_t> runs;  // indices into the listing, by seed
};
std::vector<Configuration> group_repetitions(const std::vector<results::RunRecord>& runs) {
  const auto defaults = param_defaults();
  std::map<std::string, std::size_t> index;
  std::vector<Configuration> out;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const auto& r = runs[k];
    const auto canonical = results::configuration_key(r.scenario, r.mode, r.params_json, defaults);
    const std::string key = canonical ? *canonical : r.scenario + " " + r.mode + " " + r.params_json;
    const auto [it, fresh] = index.emplace(key, out.size());
    if (fresh) out.emplace_back();
    out[it->second].runs.push_back(k);
  }
  for (auto& c : out)
    std::stable_sort(c.runs.begin(), c.runs.end(), [&](std::size_t a, std::size_t b) { return runs[a].seed < runs[b].seed; });
  return out;
}

// "1-5" for consecutive seeds, else "1,3,7".
std::string seed_list(const std::vector<results::RunRecord>& runs, const Configuration& c) {
  const std::uint64_t first = runs[c.runs.front()].seed, last = runs[c.runs.back()].seed;
  bool consecutive = true;
  for (std::size_t i = 0; i < c.runs.size(); ++i) consecutive = consecutive && runs[c.runs[i]].seed == first + i;
  if (consecutive && c.runs.size() > 1) return std::to_string(first) + "-" + std::to_string(last);
  std::string out;
  for (std::size_t i : c.runs) out += (out.empty() ? "" : ",") + std::to_string(runs[i].seed);
  return out;
}

// "5 runs in 5 configurations (1 repetition each)", "(2-5 repetitions)".
std::string count_line(std::size_t runs, const std::vector<Configuration>& configs) {
  std::size_t lo = runs, hi = 0;
  for (const auto& c : configs) lo = std::min(lo, c.runs.size()), hi = std::max(hi, c.runs.size());
  if (configs.empty()) return "0 runs";
  const std::string reps = lo == hi ? std::to_string(lo) + (lo == 1 ? " repetition each" : " repetitions each")
                                    : std::to_string(lo) + "-" + std::to_string(hi) + " repetitions";
  const auto plural = [](std::size_t n, const char* word) { return std::to_string(n) + " " + word + (n == 1 ? "" : "s"); };
  return plural(runs, "run") + " in " + plural(configs.size(), "configuration") + " (" + reps + ")";
}

void cmd_runs(const std::string& db, bool json, bool failed_only, bool per_config) {
  auto store = take(results::Store::open(db, results::Store::Mode::kReadOnly));
  auto contents = take(results::load_contents(store));
  // --failed: just the runs that failed (their error says why: a SUMO crash, a message).
  if (failed_only)
    std::erase_if(contents.runs, [](const results::RunRecord& r) { return r.status != results::RunStatus::kFailed; });
  std::map<std::string, const results::RunResult*> by_id;
  for (const auto& o : contents.outcomes) by_id[o.run.run_id] = &o.result;
  const auto configs = group_repetitions(contents.runs);
  // A run's class, "failed" for a failed run, "-" for one without a stored outcome.
  const auto class_of = [&](const results::RunRecord& r) -> std::string {
    if (r.status == results::RunStatus::kFailed) return "failed";
    const auto it = by_id.find(r.run_id);
    return it == by_id.end() ? "-" : results::outcome_name(it->second->outcome);
  };
  std::vector<std::map<std::string, results::ParamValue>> params;
  for (const auto& r : contents.runs) {
    auto p = results::flatten_params(r.params_json);
    params.push_back(p ? std::move(*p) : std::map<std::string, results::ParamValue>{});
  }
  auto keys = differing_keys(params);
  // The mode has a column of its own; the seed too (a repetition, not part of the configuration).
  std::erase_if(keys, [](const std::string& k) { return k == "mode" || k == "seed"; });
  if (per_config) {
    // One line (or object) per configuration: its repetitions and their class counts.
    constexpr const char* kClasses[] = {"crash", "near_miss", "deadlock", "incomplete", "safe", "failed", "-"};
    nlohmann::json out = nlohmann::json::array();
    if (!json)
      std::printf("%-20s %-9s %5s %-9s  %-40s  %s\n", "scenario", "mode", "reps", "seeds", "classes", "differs in");
    for (const auto& c : configs) {
      std::map<std::string, int> counts;
      for (std::size_t i : c.runs) ++counts[class_of(contents.runs[i])];
      const auto& first = contents.runs[c.runs.front()];
      if (json) {
        nlohmann::json j = {{"scenario", first.scenario}, {"mode", first.mode}, {"repetitions", c.runs.size()}};
        auto p = nlohmann::json::parse(first.params_json, nullptr, false);
        if (p.is_object()) p.erase("seed");
        j["params"] = p.is_discarded() ? nlohmann::json(first.params_json) : p;
        j["seeds"] = nlohmann::json::array();
        j["run_ids"] = nlohmann::json::array();
        for (std::size_t i : c.runs) j["seeds"].push_back(contents.runs[i].seed), j["run_ids"].push_back(contents.runs[i].run_id);
        j["classes"] = counts;
        out.push_back(std::move(j));
        continue;
      }
      std::string classes;
      for (const char* name : kClasses)
        if (const auto it = counts.find(name); it != counts.end())
          classes += (classes.empty() ? "" : " ") + std::string(name) + " " + std::to_string(it->second);
      std::printf("%-20s %-9s %5zu %-9s  %-40s  %s\n", first.scenario.c_str(), first.mode.c_str(), c.runs.size(),
                  seed_list(contents.runs, c).c_str(), classes.c_str(), label_of(params[c.runs.front()], keys).c_str());
    }
    if (json)
      std::cout << out.dump(2) << "\n";
    else
      std::printf("%s\n", count_line(contents.runs.size(), configs).c_str());
    return;
  }
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& r : contents.runs) {
      nlohmann::json j = {{"run_id", r.run_id}, {"scenario", r.scenario}, {"mode", r.mode}, {"seed", r.seed},
                          {"program_version", r.program_version}, {"build", results::build_label(r.build)},
                          {"status", results::run_status_name(r.status)},
                          {"error", r.error}, {"wall_s", r.wall_s}, {"sim_s", r.sim_s}};
      j["inputs"] = nlohmann::json::array();
      for (const auto& f : r.inputs) j["inputs"].push_back({{"role", f.role}, {"path", f.path}, {"digest", f.digest}});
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
  // One short line per run, labelled by the parameters that differ between the runs listed (the
  // full parameters are in --json): a dozen runs used to print 30 KB of JSON. The repetitions of a
  // configuration stand together, by seed.
  std::printf("%-32s %-20s %-9s %6s %-7s %-10s %10s %9s %8s  %-18s  %s\n", "run_id", "scenario", "mode", "seed",
              "status", "outcome", "closest_m", "react_s", "wall_s", "build", "differs in");
  constexpr std::size_t kErrorChars = 100;
  std::vector<std::size_t> order;
  for (const auto& c : configs) order.insert(order.end(), c.runs.begin(), c.runs.end());
  for (const std::size_t k : order) {
    const auto& r = contents.runs[k];
    const auto it = by_id.find(r.run_id);
    std::string outcome = "-";
    char closest[32] = "-", react[32] = "-";
    if (it != by_id.end()) {
      outcome = results::outcome_name(it->second->outcome);
      if (std::isfinite(it->second->closest_distance_m))
        std::snprintf(closest, sizeof closest, "%.2f", it->second->closest_distance_m);
      if (it->second->reaction_time_s) std::snprintf(react, sizeof react, "%.2f", *it->second->reaction_time_s);
    }
    std::string error = r.error.substr(0, r.error.find('\n'));
    if (error.size() > kErrorChars) error = error.substr(0, kErrorChars) + "... (runs --json has it all)";
    std::printf("%-32s %-20s %-9s %6llu %-7s %-10s %10s %9s %8.2f  %-18s  %s%s\n", r.run_id.c_str(), r.scenario.c_str(),
                r.mode.c_str(), static_cast<unsigned long long>(r.seed), results::run_status_name(r.status), outcome.c_str(), closest, react, r.wall_s,
                results::build_label(r.build).c_str(), label_of(params[k], keys).c_str(),
                error.empty() ? "" : ("  error: " + error).c_str());
  }
  std::printf("%s\n", count_line(contents.runs.size(), configs).c_str());
}

// report --out is a folder of CSVs and PNGs: refused when it is a file (the database, say) or when a
// file the report would replace there (*.csv, *.png) is the database or another SQLite file.
void check_report_folder(const std::string& db, const std::string& out_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(out_dir, ec)) return;  // created by the report
  if (!fs::is_directory(out_dir, ec))
    fail("report", "--out '" + out_dir + "' is " + (fs::equivalent(out_dir, db, ec) ? "the input database" : "a file") +
                       "; expected a folder for the CSVs and PNGs");
  for (const auto& e : fs::directory_iterator(out_dir, ec)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".csv" && ext != ".png") continue;
    std::error_code e2;
    if (fs::equivalent(e.path(), db, e2) || is_sqlite_file(e.path()))
      fail("report", "--out '" + out_dir + "': '" + e.path().filename().string() +
                         "' there is an SQLite database (the report would write over it); choose another folder");
  }
}

// --by keys: scenario, mode, seed or a parameter of the schema; an unknown key is bad input.
void cmd_report(const std::string& db, const std::string& out_dir, const std::vector<std::string>& by, bool json, double alpha) {
  if (!(alpha > 0 && alpha < 1)) fail("report", "--alpha " + std::to_string(alpha) + ": expected a level in (0, 1)");
  for (const auto& k : by)
    if (k != "scenario" && k != "mode" && k != "seed" && !scenarios::find_param(k))
      fail("report", "--by " + k + ": unknown key (expected scenario, mode, seed or a parameter `autocast scenarios` lists)");
  if (!out_dir.empty()) check_report_folder(db, out_dir);
  auto store = take(results::Store::open(db, results::Store::Mode::kReadOnly));
  const auto contents = take(results::load_contents(store));
  auto report = take(results::build_report(contents, {by, param_defaults(), alpha}));
  if (auto st = results::explain_report(store, contents, report); !st) fail(st.error(), 1);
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

// Merges into a new OUT (written under a temporary name, renamed at the end) or, with --update, into
// OUT whether or not it exists; an existing OUT's runs then count as the first input (the Slurm merge
// job uses it: a resubmitted sweep merges again into the first merge's output). With a sweep file,
// every input must hold only runs of that sweep's expansion: a shard database of another sweep is
// refused before the output is touched. Conflicts between inputs follow Store::merge_into's rules.
struct MergeArgs {
  std::string out;
  std::vector<std::string> inputs;
  std::string sweep;
  std::vector<std::string> sets;
  bool allow_mixed_builds = false;
  bool update = false;
};

void cmd_merge(const MergeArgs& a) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<std::string> inputs = a.inputs;
  if (a.update && fs::exists(a.out, ec)) {
    if (auto st = check_output_path("--update output", a.out, a.inputs, Overwrite::kUpdate); !st) fail("merge", st.error());
    const auto wal = fs::file_size(a.out + "-wal", ec);
    if (!ec && wal > 0)
      fail("merge", "--update: '" + a.out + "-wal' is not empty: a sweep may still be writing to '" + a.out +
                        "'; merge once it has finished");
    inputs.insert(inputs.begin(), a.out);
  } else {
    if (fs::exists(a.out, ec))
      fail("merge", "output '" + a.out + "' already exists" +
                        std::string(is_sqlite_file(a.out) ? " (an SQLite database)" : "") +
                        "; merge into a new file, or pass --update to merge the inputs into it");
    if (auto st = check_output_path("output", a.out, a.inputs, Overwrite::kNever); !st) fail("merge", st.error());
  }
  if (!a.sweep.empty()) {
    const auto plan = take(plan_sweep(a.sweep, a.sets));
    const std::set<std::string> ids(plan.ids.begin(), plan.ids.end());
    for (const auto& in : inputs) {
      auto store = results::Store::open(in, results::Store::Mode::kReadOnly);
      if (!store) fail("merge", store.error());
      if (auto st = check_runs_belong(*store, in, ids, a.sweep + (a.sets.empty() ? "" : " (with its --set values)")); !st)
        fail("merge", st.error());
    }
  }
  PendingFile tmp(a.out, {"-wal", "-shm", "-journal"});
  auto stats = results::Store::merge_into(tmp.path(), inputs, {a.allow_mixed_builds});
  // merge_into creates its output only after every check passed: a failure with the file there is
  // a runtime failure (exit 1), one without it bad input (exit 2).
  if (!stats) fail("merge", stats.error(), fs::exists(tmp.path(), ec) ? 1 : 2);
  if (auto st = tmp.commit(); !st) fail("merge", st.error(), 1);
  std::cout << "merged " << stats->inputs << " databases (" << stats->runs_read << " runs read";
  if (stats->duplicates) std::cout << ", " << stats->duplicates << " duplicate copies dropped";
  if (stats->failed_replaced) std::cout << ", " << stats->failed_replaced << " failed copies superseded by ok ones";
  std::cout << ") into " << a.out << ": " << stats->runs_written << " runs\n";
}

}  // namespace

void add_results_commands(CLI::App& app) {
  struct Options {
    std::string db, out_dir, baseline, candidate;
    MergeArgs merge;
    bool json = false;
    bool failed_only = false;
    bool per_config = false;
    bool strict_fingerprints = false;
    bool all_rows = false;
    bool allow_missing = false;
    std::vector<std::string> by;
    double report_alpha = 0.05;
    results::RegressOptions regress;
  };
  auto o = std::make_shared<Options>();  // shared: CLI11 callbacks outlive this function

  auto* runs = app.add_subcommand("runs", "List the runs stored in a results database");
  runs->add_option("--db", o->db, "results database (SQLite)")->required();
  runs->add_flag("--json", o->json, "print a JSON array instead of a table");
  runs->add_flag("--failed", o->failed_only, "only the runs that failed, with their errors");
  runs->add_flag("--per-config", o->per_config,
                 "one line (--json: object) per configuration: its repetitions (seeds) and their class counts");
  runs->callback([o] { cmd_runs(o->db, o->json, o->failed_only, o->per_config); });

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
  report->add_option("--alpha", o->report_alpha,
                     "one-sided level of the channel-need Fisher tests (crash rate above the highest rate's); default 0.05");
  report->callback([o] { cmd_report(o->db, o->out_dir, o->by, o->json, o->report_alpha); });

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

  auto* merge = app.add_subcommand("merge", "Combine shard databases into a new one, without duplicate runs "
                                            "(ok beats failed; two different ok copies of a run are refused)");
  merge->add_option("out", o->merge.out, "output database (must not exist, unless --update)")->required();
  merge->add_option("inputs", o->merge.inputs, "input databases (read only)")->required();
  merge->add_option("--sweep", o->merge.sweep,
                    "refuse an input holding a run this sweep file does not expand to (a shard of another sweep)");
  merge->add_option("--set", o->merge.sets, "--sweep: the --set lines the sweep ran with")->needs("--sweep");
  merge->add_flag("--allow-mixed-builds", o->merge.allow_mixed_builds,
                  "merge runs of different builds (git commits) of autocast");
  merge->add_flag("--update", o->merge.update,
                  "OUT may exist: its runs join the inputs (first) under the same rules, and the result replaces it atomically");
  merge->callback([o] { cmd_merge(o->merge); });
}

}  // namespace autocast::tools
