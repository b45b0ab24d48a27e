// `autocast bench-scheduler`: the scheduler comparison of §4.4.4 (Fig. 4.14-4.16) on generated
// intersection instances (tools/studies/generator.h). Prints a table (or JSON lines), and with --png
// writes the rows, the Fig. 4.16 latency data and the figures (tools/plots/scheduler.py).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "results/report.h"
#include "tools/cli_util.h"
#include "tools/studies/sweep.h"
#include "tools/commands.h"

namespace autocast::tools {
namespace {

constexpr std::string_view kCommand = "bench-scheduler";

struct BenchOptions {
  std::vector<int> vehicles{5, 10, 20, 40, 100, 200};
  std::vector<std::string> sets;
  bool json = false;
  std::string png_dir;
  int repeats = 5;
  int instances = 3;
  std::uint64_t seed = 1;
};

nlohmann::json row_json(const scheduler::SweepRow& r) {
  nlohmann::json j;
  j["vehicles"] = r.vehicles;
  j["algorithm"] = r.algorithm;
  if (r.skipped) {
    j["skipped"] = true;
    j["reason"] = r.reason;
    for (const char* k : {"total_reward", "reward_ratio", "compute_ms"}) j[k] = nullptr;
    return j;
  }
  j["skipped"] = false;
  j["method"] = r.method;
  j["instances"] = r.instances;
  j["total_reward"] = r.total_reward;
  j["expected_reward"] = r.expected_reward;
  j["delivered_reward"] = r.delivered_reward;
  j["reward_ratio"] = r.reward_ratio;
  j["demand_ratio"] = r.demand_ratio;
  j["demand_reward"] = r.demand_reward;
  j["objects_sent"] = r.objects_sent;
  j["sent_bytes"] = r.sent_bytes;
  j["objects_per_vehicle"] = r.objects_per_vehicle;
  j["useful_object_share"] = r.useful_object_share;
  j["useful_pair_share"] = r.useful_pair_share;
  j["compute_ms"] = r.compute_ms;
  j["compute_ms_max"] = r.compute_ms_max;
  if (r.upper_bound > 0.0) {
    j["upper_bound"] = r.upper_bound;
    j["fraction_of_upper_bound"] = r.expected_reward / r.upper_bound;
  }
  return j;
}

void print_row(const scheduler::SweepRow& r) {
  if (r.skipped) {
    std::printf("%8d  %-11s  skipped: %s\n", r.vehicles, r.algorithm.c_str(), r.reason.c_str());
  } else {
    char of_ub[16] = "       -";  // no bound when it exceeds optimal_max_cells
    if (r.upper_bound > 0.0) std::snprintf(of_ub, sizeof of_ub, "%7.2f%%", 100.0 * r.expected_reward / r.upper_bound);
    std::printf("%8d  %-11s  %12.2f  %12.2f  %7.1f%%  %7.1f%%  %s  %8.1f  %8.1f  %12.4f  %s\n", r.vehicles, r.algorithm.c_str(),
                r.total_reward, r.expected_reward, 100.0 * r.reward_ratio, 100.0 * r.demand_ratio, of_ub, r.objects_sent,
                r.sent_bytes / 1000.0, r.compute_ms, r.method.c_str());
  }
  std::fflush(stdout);
}

void run(const BenchOptions& o) {
  scheduler::SweepConfig cfg;
  cfg.vehicles = o.vehicles;
  cfg.repeats = o.repeats;
  cfg.instances = o.instances;
  cfg.seed = o.seed;
  for (const std::string& kv : o.sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) fail(kCommand, "--set " + kv + ": expected key=value");
    if (Status st = scheduler::set_sweep_param(cfg, kv.substr(0, eq), kv.substr(eq + 1)); !st.ok()) fail(kCommand, st.error());
  }
  if (cfg.repeats < 1 || cfg.instances < 1) fail(kCommand, "--repeats and --instances must be >= 1");
  for (int v : cfg.vehicles) {
    if (v < 1) fail(kCommand, "--vehicles " + std::to_string(v) + ": expected positive vehicle counts");
  }
  if (!o.json) {
    // ratio = delivered / scheduled; of_demand = delivered / all reward on offer; of_ub = expected
    // reward / certified upper bound on the optimum (optimal_upper_bound); sent_kB = bytes scheduled per
    // interval / 1000 (sent_kB / sent = the mean size of a sent object).
    std::printf("%8s  %-11s  %12s  %12s  %8s  %8s  %8s  %8s  %8s  %12s  %s\n", "vehicles", "algorithm", "total_reward",
                "expected", "ratio", "of_demand", "of_ub", "sent", "sent_kB", "compute_ms", "method");
  }
  Expected<scheduler::SweepResult> res = scheduler::run_sweep(cfg, [&](const scheduler::SweepRow& r) {
    if (o.json) {
      std::printf("%s\n", row_json(r).dump().c_str());
      std::fflush(stdout);
    } else {
      print_row(r);
    }
  });
  if (!res.ok()) fail(kCommand, res.error());
  if (o.png_dir.empty()) return;

  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(o.png_dir, ec);
  if (ec) fail(kCommand, "--png " + o.png_dir + ": cannot create directory (" + ec.message() + ")");
  const fs::path dir(o.png_dir);
  {
    nlohmann::json all = nlohmann::json::array();
    for (const auto& r : res->rows) all.push_back(row_json(r));
    std::ofstream f(dir / "scheduler_rows.json");
    f << all.dump(1) << "\n";
    if (!f) fail(kCommand, "cannot write " + (dir / "scheduler_rows.json").string());
  }
  {
    std::ofstream f(dir / "fig4_16_latency.csv");
    f << "vehicles,algorithm,latency_ms,normalized_reward,scheduled_reward,delivered_reward\n";
    for (const auto& p : res->latency) {
      f << p.vehicles << "," << p.algorithm << "," << p.latency_ms << "," << p.normalized_reward << ","
        << p.scheduled_reward << "," << p.delivered_reward << "\n";
    }
    if (!f) fail(kCommand, "cannot write " + (dir / "fig4_16_latency.csv").string());
  }
  const std::string script = std::string(AUTOCAST_SOURCE_DIR) + "/tools/plots/scheduler.py";
  const auto python = results::find_python("matplotlib");
  if (!python) fail(kCommand, python.error(), 1);
  const std::string cmd =
      results::shell_quote(*python) + " " + results::shell_quote(script) + " " + results::shell_quote(dir.string());
  if (std::system(cmd.c_str()) != 0) fail(kCommand, "plotting failed (" + cmd + ")", 1);
  if (!o.json) std::printf("wrote %s/{scheduler_rows.json, fig4_16_latency.csv, fig4_14_rewards.png, fig4_15_compute.png, fig4_16_latency.png}\n", o.png_dir.c_str());
}

}  // namespace

void add_bench_scheduler_command(CLI::App& app) {
  auto opts = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench-scheduler",
      "Compare the optimal, FPTAS and greedy schedulers and the agnostic and round_robin baselines on generated "
      "intersection instances "
      "(chapter 4, Fig. 4.14-4.16)");
  cmd->add_option("--vehicles", opts->vehicles, "vehicle counts, comma separated")->delimiter(',')->capture_default_str();
  cmd->add_option("--set", opts->sets,
                  "key=value: generator keys (domain_radius_m, frames, bandwidth_mbps, p_d50_m, ...) or scheduler keys "
                  "(fptas_epsilon, fptas_max_cells, optimal_max_mdp_items, optimal_max_cells, instances, repeats)");
  cmd->add_flag("--json", opts->json, "print one JSON object per (vehicles, algorithm) row");
  cmd->add_option("--png", opts->png_dir, "write rows, Fig. 4.16 CSV and PNG figures into this directory");
  cmd->add_option("--repeats", opts->repeats, "timing repeats per instance (median reported)")->capture_default_str();
  cmd->add_option("--instances", opts->instances, "instances per vehicle count")->capture_default_str();
  cmd->add_option("--seed", opts->seed, "run seed")->capture_default_str();
  cmd->callback([opts] { run(*opts); });
}

}  // namespace autocast::tools
