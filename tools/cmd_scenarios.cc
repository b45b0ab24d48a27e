// `autocast scenarios` and `autocast run`: list the built-in scenarios, run one scenario (or a
// user's .sumocfg) and store it.
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <cstdio>
#include <optional>
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "results/store.h"
#include "scenarios/scenario.h"
#include "scenarios/sumo_files.h"
#include "sim/run.h"
#include "tools/cli_util.h"
#include "tools/commands.h"
#include "tools/supervise.h"

namespace autocast::tools {
namespace {

void list_scenarios(bool as_json) {
  nlohmann::json all = nlohmann::json::array();
  for (const auto& name : scenarios::builtin_scenarios()) {
    auto sc = scenarios::load_scenario(name);
    if (!sc) fail(sc.error());
    nlohmann::json params = nlohmann::json::object();
    for (const auto& spec : scenarios::param_schema())
      params[spec.key] = {{"default", scenarios::param_to_string(sc->params.values().at(spec.key))},
                          {"unit", spec.unit},
                          {"range", scenarios::param_range(spec)},
                          {"help", spec.help}};
    all.push_back({{"name", sc->name}, {"nhtsa", sc->nhtsa_number}, {"description", sc->description}, {"params", params}});
  }
  if (as_json) {
    std::cout << all.dump(2) << "\n";
    return;
  }
  for (const auto& s : all) {
    std::printf("%-12s NHTSA #%-3d %s\n", s["name"].get<std::string>().c_str(), s["nhtsa"].get<int>(),
                s["description"].get<std::string>().c_str());
  }
  std::printf("\nparameters (--set key=value); where the scenarios differ, defaults are left_turn / overtaking / red_light:\n");
  std::printf("  %-32s %-14s %-6s %-24s %s\n", "key", "default", "unit", "accepts", "meaning");
  for (const auto& spec : scenarios::param_schema()) {
    std::string defaults;
    for (const auto& s : all) {
      const std::string d = s["params"][spec.key]["default"].get<std::string>();
      if (defaults.find(d) == std::string::npos) defaults += (defaults.empty() ? "" : " / ") + d;
    }
    std::printf("  %-32s %-14s %-6s %-24s %s\n", spec.key.c_str(), defaults.c_str(), spec.unit.c_str(),
                scenarios::param_range(spec).c_str(), spec.help.c_str());
  }
}

struct RunArgs {
  std::string scenario;
  std::string sumocfg;
  std::vector<std::string> sets;
  std::string db;
  bool json = false;
};

// A new results file must be creatable before a run costs anything; it is only created once the run
// has an outcome to store (bad input then leaves no empty database behind).
Status check_db_path(const std::string& db) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(db, ec)) {
    auto store = results::Store::open(db, results::Store::Mode::kExisting);
    return store ? ok_status() : Status(store.error());
  }
  const fs::path dir = fs::absolute(db, ec).parent_path();
  if (!fs::is_directory(dir, ec)) return Error{"--db " + db + ": folder " + dir.string() + " does not exist"};
  if (::access(dir.c_str(), W_OK) != 0)
    return Error{"--db " + db + ": cannot create it in " + dir.string() + ": " + std::strerror(errno)};
  return ok_status();
}

// Stores a run's outcome, or its failure; the message of a store that refuses (disk full, ...).
Status store_run(const std::string& db, const scenarios::Scenario& sc, const Expected<sim::RunOutput>& out) {
  if (db.empty()) return ok_status();
  AC_ASSIGN_OR_RETURN(results::Store store, results::Store::open(db));
  if (out) return store.write_run(out->record, out->result, out->series, out->schedules, out->deliveries, sim::run_extras(sc, *out));
  return store.write_run(failed_record(sc, out.error().message), std::nullopt);
}

void print_run(const RunArgs& a, const scenarios::Scenario& scenario, const sim::RunOutput& result);

// The run itself, in a child process (tools/supervise.h): SUMO may crash on a malformed network.
int run_child(const RunArgs& a, const scenarios::Scenario& sc, sim::RunProgress& progress) {
  bool input_error = false;
  auto out = sim::run_scenario(sc, &input_error, &progress);
  if (!out && input_error) fail(out.error(), 2);  // unloadable files, a missing ego: bad input, nothing stored
  if (auto st = store_run(a.db, sc, out); !st) fail(st.error(), 1);
  if (!out) fail(out.error(), 1);  // a failed simulation is stored as failed
  print_run(a, sc, *out);
  return 0;
}

void run_command(const RunArgs& a) {
  if (a.scenario.empty() == a.sumocfg.empty()) fail(Error{"run: give exactly one of --scenario NAME or --sumocfg FILE"});
  auto sc = a.sumocfg.empty() ? scenarios::load_scenario(a.scenario, a.sets) : scenarios::sumocfg_scenario(a.sumocfg, a.sets);
  if (!sc) fail(sc.error());
  if (auto st = sim::check_sumocfg_ego(*sc); !st) fail(st.error());  // --set ego: before anything is opened
  if (!a.db.empty())
    if (auto st = check_db_path(a.db); !st) fail(st.error());  // a bad --db path must not cost a whole run
  const SharedProgress progress;
  const ChildEnd end = take(run_in_child(progress, [&](sim::RunProgress& p) {
    try {
      return run_child(a, *sc, p);
    } catch (const CLI::RuntimeError& e) {  // fail() in the child: its line is printed, pass the code on
      return e.get_exit_code();
    }
  }), 1);
  if (end.signal == 0) {
    if (end.exit_code != 0) throw CLI::RuntimeError(end.exit_code);
    return;
  }
  // The child died: say why in one line, and keep the failure in the store like any failed run.
  const std::string why = crash_reason(end.signal, progress.get(), *sc);
  if (auto st = store_run(a.db, *sc, Error{why}); !st) fail("run", why + " (and it could not be stored: " + st.error().message + ")", 1);
  fail("run", why, 1);
}

void print_run(const RunArgs& a, const scenarios::Scenario& scenario, const sim::RunOutput& result) {
  const scenarios::Scenario* sc = &scenario;
  const sim::RunOutput* out = &result;
  const auto& r = out->result;
  if (a.json) {
    nlohmann::json j = {{"run_id", out->record.run_id}, {"scenario", out->record.scenario}, {"mode", out->record.mode},
                        {"build", out->record.build},
                        {"outcome", results::outcome_name(r.outcome)},
                        {"closest_distance_m", std::isfinite(r.closest_distance_m) ? nlohmann::json(r.closest_distance_m) : nlohmann::json()},
                        {"wall_s", out->record.wall_s}, {"sim_s", out->record.sim_s}, {"traffic_steps", out->traffic_steps}};
    if (r.crash_time_s) j["crash_time_s"] = *r.crash_time_s;
    const auto finite = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    j["min_ttc_s"] = finite(r.min_ttc_s);  // null: never on a collision course
    j["pet_s"] = finite(r.pet_s);          // null: the paths never shared a conflict area
    j["max_drac_mps2"] = r.max_drac_mps2;
    j["closest_in_conflict_m"] = finite(r.closest_in_conflict_m);
    auto opt = [&](const char* key, const std::optional<double>& v) {
      if (v) j[key] = *v;
    };
    opt("reaction_time_s", r.reaction_time_s);
    opt("aware_own_s", r.aware_own_s);
    opt("aware_shared_s", r.aware_shared_s);
    if (r.awareness_source) j["awareness_source"] = results::awareness_source_name(*r.awareness_source);
    opt("reward_ratio", r.reward_ratio);
    opt("delivered_scheduled_ratio", r.delivered_scheduled_ratio);
    opt("object_loss_rate", r.object_loss_rate);
    opt("scheduled_latency_ms", r.scheduled_latency_ms);
    opt("staleness_ms", r.staleness_ms);
    j["fingerprint"] = r.fingerprint;
    if (!out->contacts.empty())
      j["first_contact"] = out->contacts.front().a + "-" + out->contacts.front().b + "@" + std::to_string(out->contacts.front().t_s);
    if (!out->schedules.empty()) j["scheduled_objects"] = out->schedules.size();
    if (!out->deliveries.empty()) j["deliveries"] = out->deliveries.size();
    if (!sc->sumocfg.empty()) {
      j["max_vehicles"] = out->max_vehicles;
      j["departed"] = out->departed;
      j["equipped"] = out->equipped.size();
      j["rsus"] = out->rsus.size();
      // Distributed AutoCast's regions: how many were elected, and how many leaders' schedules delivered.
      std::size_t delivering = 0;
      for (const auto& g : out->regions) delivering += g.delivered > 0 ? 1 : 0;
      j["regions"] = {{"elected", out->regions.size()}, {"delivered", delivering}};
    }
    if (r.awareness_ratio)
      j["awareness"] = {{"radius_m", r.awareness_ratio->radius_m}, {"own", r.awareness_ratio->own},
                        {"combined", r.awareness_ratio->combined}, {"samples", r.awareness_ratio->samples}};
    std::cout << j.dump() << "\n";
  } else if (!sc->sumocfg.empty()) {
    std::printf("%s  %s  mode=%s  vehicles departed %d, at most %d at once, equipped %zu, RSUs %zu, %d steps, sim %.1f s, wall %.2f s\n",
                out->record.run_id.c_str(), out->record.scenario.c_str(), out->record.mode.c_str(), out->departed,
                out->max_vehicles, out->equipped.size(), out->rsus.size(), out->traffic_steps, out->record.sim_s,
                out->record.wall_s);
    if (!sc->config.equip.ego.empty())
      std::printf("  ego %s: outcome=%s  closest=%.2f m  min TTC %.2f s  PET %.2f s\n", sc->config.equip.ego.c_str(),
                  results::outcome_name(r.outcome), r.closest_distance_m, r.min_ttc_s, r.pet_s);
    if (r.awareness_ratio)
      std::printf("  awareness within %.0f m: own sensors %.3f, with received objects %.3f (%lld samples)\n",
                  r.awareness_ratio->radius_m, r.awareness_ratio->own, r.awareness_ratio->combined, r.awareness_ratio->samples);
  } else {
    std::printf("%s  %-10s mode=%-8s outcome=%-10s closest=%.2f m  min TTC %.2f s  PET %.2f s  sim %.1f s  wall %.2f s\n",
                out->record.run_id.c_str(), out->record.scenario.c_str(), out->record.mode.c_str(),
                results::outcome_name(r.outcome), r.closest_distance_m, r.min_ttc_s, r.pet_s, out->record.sim_s,
                out->record.wall_s);
  }
}

}  // namespace

void add_scenario_commands(CLI::App& app) {
  auto* list = app.add_subcommand("scenarios", "List the built-in scenarios and their parameters with defaults");
  static bool scenarios_json = false;  // CLI11 binds options to storage that outlives parse()
  list->add_flag("--json", scenarios_json, "print JSON");
  list->callback([] { list_scenarios(scenarios_json); });

  static RunArgs args;
  auto* run = app.add_subcommand("run", "Run one scenario (or a user's .sumocfg) and store the result");
  run->add_option("--scenario", args.scenario, "built-in scenario name or a scenario .toml");
  run->add_option("--sumocfg", args.sumocfg, "run a SUMO configuration of your own (SUMO drives everyone; --set mode=autocast penetration=...)");
  run->add_option("--set", args.sets, "override a parameter: key=value (repeatable)");
  run->add_option("--db", args.db, "SQLite results file");
  run->add_flag("--json", args.json, "print one JSON object");
  run->callback([] { run_command(args); });
}

}  // namespace autocast::tools
