// `autocast validate [--quick] --out DIR`: every comparison with published results the project makes,
// run by the same library code the tests use, written to DIR/validation.md (and its figures and CSVs
// under DIR/validation/). Each section gives the source, the set-up, ours against theirs, the
// tolerance and the verdict; the header names the build. Exit 1 when a comparison is outside its
// tolerance, 2 on bad input.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "radio_models/pathloss.h"
#include "radio_models/pathloss_reference.h"
#include "results/report.h"
#include "results/store.h"
#include "sim/core/build_info.h"
#include "sim/ssm_crosscheck.h"
#include "tools/cli_util.h"
#include "tools/commands.h"
#include "tools/studies/ieee80211p_reference.h"
#include "tools/studies/sweep.h"
#include "tools/studies/umh_mode4_reference.h"

namespace autocast::tools {
namespace {

namespace fs = std::filesystem;
constexpr std::string_view kCommand = "validate";
// Mode 4 against the UMH simulations: |ours - theirs| at each compared distance, as for 802.11p.
constexpr double kMode4TolPdr = 0.05;

struct Options {
  std::string out;
  bool quick = false;
  int jobs = 0;  // sweep workers; 0 = the cores
  int repeat = 5;          // repetitions (seeds 1..N) of every NHTSA configuration in the full run
  std::string nhtsa_db;    // a store of that sweep already run: reported instead of running it again
  std::vector<std::string> only;  // section names (kSectionNames) to run; empty: all
};

// The names `--only` takes, in report order.
constexpr const char* kSectionNames[] = {"pathloss", "80211p", "mode4", "schedulers", "lidar", "nhtsa", "ssm"};

// One comparison: what it compares, how, and whether ours is within the tolerance.
struct Section {
  std::string title;
  std::string source;     // the published result
  std::string setup;      // how we ran ours (sample sizes included)
  std::string tolerance;
  std::string body;       // Markdown: ours against theirs
  bool pass = true;
  bool ran = true;        // false: no comparison possible (said why in body); not a failure
  // false: a known open gap, reported with its verdict but not failing the command (said why in setup)
  bool gating = true;
  double seconds = 0.0;
};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string pct(double v) { return fmt("%.1f%%", 100.0 * v); }

// Runs a shell command, stdout captured; returns (exit code, output).
std::pair<int, std::string> capture(const std::string& cmd) {
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, ""};
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

fs::path self_exe() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) fail(kCommand, "cannot find this program's path (/proc/self/exe: " + ec.message() + ")", 1);
  return p;
}

// --- TR 37.885 / TR 36.885 path loss ---------------------------------------------------------------

Section pathloss_section() {
  Section s;
  s.title = "Path loss: TR 37.885 and TR 36.885 / WINNER+ B1";
  s.source = "3GPP TR 37.885 Table 6.2.1-1 (highway and urban V2V: LOS, NLOSv with the car blocker's loss, NLOS), "
             "TR 36.885 / WINNER+ B1 and free space, as `../shared/reference/channel.md` writes them; each value "
             "computed by hand (python) from those formulas, and channel.md §1a's own B1 figures "
             "(`radio_models/pathloss_reference.h`).";
  s.setup = "`radio::median_pathloss_db` at 5.9 GHz, antennas 1.5 m, car blocker 1.6 m, at " +
            std::to_string(radio::kPathLossReferenceDistances.size()) + " distances (10 to 1000 m) per model and state.";
  s.tolerance = fmt("%.2f dB", radio::kPathLossReferenceTolDb) + " per value; channel.md's B1 figures " + fmt("%.2f dB", radio::kB1FigureTolDb);
  std::ostringstream b;
  b << "| model | state | B1 environment height (m) | ours at 10 / 300 / 1000 m (dB) | reference (dB) | max abs diff (dB) | verdict |\n"
       "|---|---|---:|---|---|---:|---|\n";
  for (const auto& c : radio::pathloss_reference_cases()) {
    radio::PathLossParams p;
    p.b1_environment_height_m = c.env_height_m;
    double worst = 0.0;
    std::vector<double> ours;
    for (std::size_t i = 0; i < radio::kPathLossReferenceDistances.size(); ++i) {
      auto pl = radio::median_pathloss_db(c.model, c.state, radio::kPathLossReferenceDistances[i], p);
      const double v = pl.ok() ? *pl : std::nan("");
      ours.push_back(v);
      worst = std::isfinite(v) ? std::max(worst, std::abs(v - c.expected_db[i])) : INFINITY;
    }
    const bool ok = worst <= radio::kPathLossReferenceTolDb;
    s.pass = s.pass && ok;
    b << "| " << radio::pathloss_model_name(c.model) << " | " << radio::link_state_name(c.state) << " | "
      << fmt("%.1f", c.env_height_m) << " | " << fmt("%.2f", ours[0]) << " / " << fmt("%.2f", ours[3]) << " / "
      << fmt("%.2f", ours[5]) << " | " << fmt("%.2f", c.expected_db[0]) << " / " << fmt("%.2f", c.expected_db[3])
      << " / " << fmt("%.2f", c.expected_db[5]) << " | " << fmt("%.4f", worst) << " | " << (ok ? "pass" : "**FAIL**")
      << " |\n";
  }
  b << "\n| channel.md §1a figure | ours (dB) | theirs (dB) | verdict |\n|---|---:|---:|---|\n";
  for (const auto& f : radio::b1_channel_md_figures()) {
    radio::PathLossParams p;
    p.b1_environment_height_m = f.env_height_m;
    const double v = radio::b1_los_db(f.d_m, p);
    const bool ok = std::abs(v - f.expected_db) <= radio::kB1FigureTolDb;
    s.pass = s.pass && ok;
    b << "| B1 LOS at " << fmt("%.0f", f.d_m) << " m, h' = " << fmt("%.1f", 1.5 - f.env_height_m) << " m | "
      << fmt("%.2f", v) << " | " << fmt("%.1f", f.expected_db) << " | " << (ok ? "pass" : "**FAIL**") << " |\n";
  }
  s.body = b.str();
  return s;
}

// --- 802.11p against Sepulcre et al. 2021 ----------------------------------------------------------

Section ieee80211p_section(bool quick, const fs::path& files) {
  Section s;
  s.title = "802.11p PDR against Sepulcre et al. 2021";
  s.source = "M. Sepulcre, M. Gonzalez-Martin, J. Gozalvez, R. Molina-Masegosa, B. Coll-Perales, \"Analytical Models "
             "of the Performance of IEEE 802.11p Vehicle to Vehicle Communications\", IEEE TVT, Nov. 2021 "
             "(DOI 10.1109/TVT.2021.3124708): the PDR of their simulations (`simulations/PDR_*.fig` of "
             "github.com/msepulcre/IEEE802.11p-model), copied as numbers into "
             "`tools/studies/test/data/sepulcre2021_80211p_pdr.csv`.";
  const int seeds = 4;
  std::vector<radio::Sepulcre2021Config> configs = radio::sepulcre2021_configs();
  if (quick) configs = {{0.06, 10, 190}, {0.12, 10, 500}, {0.12, 25, 190}};
  s.setup = "`autocast channel-study` (`radio::compare_with_sepulcre2021`) configured as their `model80211p.m`: "
            "23 dBm, 6 Mb/s, 10 MHz, sensing -85 dBm, WINNER+ B1 LOS at 5.89 GHz with the free-space floor, 3 dB "
            "shadowing, Goubet et al.'s FER table, payload + 30 B of headers; a 5 km ring of 6 lanes, 30 m/s, "
            "seeds 1-" + std::to_string(seeds) + " pooled, 2.5 s each. " +
            (quick ? std::string("--quick: 3 of the 6 published configurations.") : std::string("All 6 published configurations."));
  s.tolerance = fmt("%.2f", radio::kSepulcre2021TolPdr) + " absolute PDR at each of 25, 75, ..., 375 m";
  std::ostringstream b, csv;
  csv << "density_veh_per_m,rate_hz,payload_bytes,distance_m,ours,theirs\n";
  b << "| configuration | 25 m | 75 m | 125 m | 175 m | 225 m | 275 m | 325 m | 375 m | max abs diff | verdict |\n"
       "|---|---|---|---|---|---|---|---|---|---:|---|\n";
  const fs::path data = radio::sepulcre2021_data_file(AUTOCAST_SOURCE_DIR);
  for (const auto& c : configs) {
    auto rows = radio::compare_with_sepulcre2021(data, c, seeds);
    if (!rows.ok()) fail(kCommand, rows.error(), 1);
    double worst = 0.0;
    b << "| " << fmt("%.0f", c.density_veh_per_m * 1000) << " veh/km, " << c.rate_hz << " Hz, " << c.payload_bytes << " B |";
    for (const auto& p : *rows) {
      worst = std::max(worst, std::abs(p.ours - p.theirs));
      b << " " << fmt("%.3f", p.ours) << " / " << fmt("%.3f", p.theirs) << " |";
      csv << c.density_veh_per_m << "," << c.rate_hz << "," << c.payload_bytes << "," << p.distance_m << "," << p.ours
          << "," << p.theirs << "\n";
    }
    const bool ok = worst <= radio::kSepulcre2021TolPdr;
    s.pass = s.pass && ok;
    b << " " << fmt("%.3f", worst) << " | " << (ok ? "pass" : "**FAIL**") << " |\n";
  }
  std::ofstream(files / "ieee80211p_pdr.csv") << csv.str();
  s.body = "PDR ours / theirs.\n\n" + b.str() + "\nData: [validation/ieee80211p_pdr.csv](validation/ieee80211p_pdr.csv).\n";
  return s;
}

// --- LTE-V2X mode 4 against the UMH simulations ----------------------------------------------------

Section mode4_section(bool quick, const fs::path& files) {
  Section s;
  s.title = "LTE-V2X mode 4 PDR against the UMH simulations";
  s.source = "M. Gonzalez-Martin, M. Sepulcre, R. Molina-Masegosa, J. Gozalvez, \"Analytical Models of the Performance "
             "of C-V2X Mode 4 Vehicular Communications\", IEEE TVT 68(2), 2019 (DOI 10.1109/TVT.2018.2888704): the PDR "
             "of their Veins-based mode-4 simulator (the \"PDR Simulation\" lines of `fig/*_PDR.fig` in "
             "github.com/msepulcre/C-V2X), copied as numbers into `tools/studies/test/data/umh2019_mode4_pdr.csv`.";
  const int seeds = quick ? 1 : 2;
  std::vector<radio::Umh2019Config> configs = radio::umh2019_configs();
  if (quick) configs = {{0.1, 10, 20, 4}, {0.3, 10, 20, 4}};
  s.setup = "`autocast channel-study --set mac=sps` (`radio::compare_with_umh2019`) with their propagation (WINNER+ B1 "
            "LOS at 5.91 GHz, h' = 1.5 m, free-space floor, 3 dB shadowing, no antenna gain), sensing threshold "
            "-90.5 dBm, 190 B; S subchannels as 50 PRB / S (12 PRB at LTE MCS 9 for S = 4, 25 PRB at MCS 7 for "
            "S = 2: one subchannel per packet, as theirs), our logistic PER curve (not their BLER table), SB-SPS "
            "keep probability 0.8; a 5 km ring of 6 lanes, 30 m/s, " +
            (seeds == 1 ? std::string("seed 1") : "seeds 1-" + std::to_string(seeds) + " pooled") +
            ", 2 s each after the 1 s sensing window. This comparison is new and open: our SB-SPS loses more "
            "packets than their simulator, the more the busier the channel; it is reported, not gating, until "
            "that is understood. " + (quick ? std::string("--quick: 2 of the 12 published configurations, 1 seed.")
                                                 : std::string("All 12 published configurations."));
  s.tolerance = fmt("%.2f", kMode4TolPdr) + " absolute PDR at each of 25, 75, ..., 475 m (not gating: open)";
  // A known gap, not yet calibrated: our SB-SPS loses more than their simulator, the more the busier
  // the channel. Reported so that it shows; it does not fail the command until it is understood.
  s.gating = false;
  std::ostringstream b, csv;
  csv << "density_veh_per_m,rate_hz,tx_power_dbm,subchannels,distance_m,ours,theirs\n";
  b << "| configuration | 25 m | 125 m | 225 m | 325 m | 425 m | 475 m | max abs diff | verdict |\n"
       "|---|---|---|---|---|---|---|---:|---|\n";
  const fs::path data = radio::umh2019_data_file(AUTOCAST_SOURCE_DIR);
  for (const auto& c : configs) {
    auto rows = radio::compare_with_umh2019(data, c, seeds);
    if (!rows.ok()) fail(kCommand, rows.error(), 1);
    double worst = 0.0;
    b << "| " << fmt("%.0f", c.density_veh_per_m * 1000) << " veh/km, " << c.rate_hz << " Hz, " << c.tx_power_dbm
      << " dBm, S " << c.subchannels << " |";
    for (const auto& p : *rows) {
      worst = std::max(worst, std::abs(p.ours - p.theirs));
      if (p.distance_m % 100 == 25 || p.distance_m == 475) b << " " << fmt("%.3f", p.ours) << " / " << fmt("%.3f", p.theirs) << " |";
      csv << c.density_veh_per_m << "," << c.rate_hz << "," << c.tx_power_dbm << "," << c.subchannels << ","
          << p.distance_m << "," << p.ours << "," << p.theirs << "\n";
    }
    const bool ok = worst <= kMode4TolPdr;
    s.pass = s.pass && ok;
    b << " " << fmt("%.3f", worst) << " | " << (ok ? "pass" : "outside") << " |\n";
  }
  std::ofstream(files / "mode4_pdr.csv") << csv.str();
  s.body = "PDR ours / theirs.\n\n" + b.str() + "\nData: [validation/mode4_pdr.csv](validation/mode4_pdr.csv).\n";
  return s;
}

// --- Scheduler figures (Fig. 4.14) -----------------------------------------------------------------

Section scheduler_section(bool quick, const fs::path& files) {
  Section s;
  s.title = "Schedulers against the chapter's Fig. 4.14-4.15";
  s.source = "AutoCast chapter 4, §4.4.4 and Fig. 4.14-4.15 (`../shared/reference/seed-chapter4-autocast.txt`): greedy "
             "less than 2% below optimal; only greedy schedules 40 vehicles inside the 100 ms interval; agnostic up "
             "to 40% below greedy.";
  scheduler::SweepConfig cfg;
  cfg.vehicles = {5, 10, 20, 40};
  cfg.instances = quick ? 5 : 20;
  cfg.repeats = quick ? 1 : 5;
  cfg.seed = 1;
  cfg.latency_vehicles = {};
  s.setup = "`autocast bench-scheduler` (`scheduler::run_sweep`) on the intersection generator's instances "
            "(`tools/studies/generator.h`), vehicles 5, 10, 20, 40 (the chapter's x-axis), " +
            std::to_string(cfg.instances) + " instances per count, " + std::to_string(cfg.repeats) +
            " timing repeats, seed 1" + (quick ? " (--quick: 5 instances, 1 repeat; full: 20 and 5)." : ".");
  s.tolerance = "greedy's scheduled reward >= 98% of optimal's wherever optimal ran; greedy's median compute time "
                "at 40 vehicles < 100 ms. Agnostic / greedy: reported, not a pass/fail check (the instances differ "
                "from the chapter's, see docs/studies.md)";
  auto res = scheduler::run_sweep(cfg);
  if (!res.ok()) fail(kCommand, res.error(), 1);
  std::map<int, std::map<std::string, scheduler::SweepRow>> by;
  for (const auto& r : res->rows) by[r.vehicles][r.algorithm] = r;
  std::ostringstream b, csv;
  csv << "vehicles,algorithm,skipped,total_reward,expected_reward,objects_sent,compute_ms\n";
  for (const auto& r : res->rows)
    csv << r.vehicles << "," << r.algorithm << "," << (r.skipped ? 1 : 0) << "," << r.total_reward << ","
        << r.expected_reward << "," << r.objects_sent << "," << r.compute_ms << "\n";
  std::ofstream(files / "scheduler_rows.csv") << csv.str();
  b << "| vehicles | greedy reward | greedy / optimal (chapter: > 98%) | agnostic / greedy (chapter: >= ~60%) | "
       "round_robin / greedy | greedy compute ms | verdict |\n|---:|---:|---:|---:|---:|---:|---|\n";
  for (const auto& entry : by) {
    const int n = entry.first;
    const auto& algs = entry.second;  // a plain reference: the lambda below captures it
    const auto g = algs.find("greedy");
    if (g == algs.end() || g->second.skipped) continue;
    const double gr = g->second.total_reward;
    auto ratio_of = [&](const char* a) -> std::optional<double> {
      const auto it = algs.find(a);
      if (it == algs.end() || it->second.skipped) return std::nullopt;
      return a == std::string("optimal") ? (it->second.total_reward > 0 ? gr / it->second.total_reward : 1.0)
                                         : (gr > 0 ? it->second.total_reward / gr : 1.0);
    };
    const auto opt = ratio_of("optimal");
    bool ok = !opt || *opt >= 0.98;
    if (n == 40) ok = ok && g->second.compute_ms < 100.0;
    s.pass = s.pass && ok;
    auto show = [](const std::optional<double>& v) { return v ? fmt("%.1f%%", 100.0 * *v) : std::string("(not run)"); };
    b << "| " << n << " | " << fmt("%.2f", gr) << " | " << show(opt) << " | " << show(ratio_of("agnostic")) << " | "
      << show(ratio_of("round_robin")) << " | " << fmt("%.4f", g->second.compute_ms) << " | " << (ok ? "pass" : "**FAIL**")
      << " |\n";
  }
  s.body = b.str() + "\nReward = scheduled reward, sum of y = (1 - v) r over the sent objects (Fig. 4.14 top). Rows: "
                     "[validation/scheduler_rows.csv](validation/scheduler_rows.csv).\n";
  return s;
}

// --- LiDAR against a raw Embree loop ---------------------------------------------------------------

Section lidar_section(bool quick) {
  Section s;
  s.title = "LiDAR scan rate against a raw Embree loop";
  s.source = "Embree 3's own `rtcIntersect1` and coherent `rtcIntersect16` loops over the same rays on the same scene "
             "(`tools/bench/lidar.cc`): the ceiling our LiDAR's tracing can reach.";
  const int vehicles = quick ? 10 : 40;
  const int frames = quick ? 2 : 4;
  s.setup = "`build/tools/bench/lidar --vehicles " + std::to_string(vehicles) + " --frames " + std::to_string(frames) +
            "`: HDL-64E on every vehicle of a 3 x 3 road grid, 2 threads, best frame; ours = the full scan (rays, "
            "tracing with the analytic ground, noise, points)" + (quick ? " (--quick: 10 vehicles, 2 frames; full: 40 and 4)." : ".");
  s.tolerance = "ours / best raw loop >= 0.8 by CPU time (the bench's target)";
  const fs::path bench = self_exe().parent_path() / "bench" / "lidar";
  if (!fs::exists(bench)) {
    s.pass = false;
    s.body = "**Not run**: `" + bench.string() + "` is not built (`cmake --build build --target bench_lidar`).\n";
    return s;
  }
  const auto [code, out] = capture(results::shell_quote(bench.string()) + " --vehicles " + std::to_string(vehicles) +
                                   " --frames " + std::to_string(frames) + " 2>&1");
  const std::string key = "ratio ours(analytic ground) / best raw: ";
  const auto at = out.find(key);
  if (code != 0 || at == std::string::npos) {
    s.pass = false;
    s.body = "**Failed**: the bench exited " + std::to_string(code) + ":\n\n```\n" + out + "```\n";
    return s;
  }
  const double ratio = std::strtod(out.c_str() + at + key.size(), nullptr);
  s.pass = ratio >= 0.8;
  std::string table;
  for (const char* row : {"ours (packets + analytic ground", "ours (packets, ground traced", "raw rtcIntersect1 loop",
                          "raw rtcIntersect16 coherent", "ratio "}) {
    for (auto p = out.find(row); p != std::string::npos; p = out.find(row, p + 1)) {
      if (p > 0 && out[p - 1] != '\n') continue;
      table += out.substr(p, out.find('\n', p) - p + 1);
    }
  }
  s.body = "| ours / best raw (CPU time) | target | verdict |\n|---:|---:|---|\n| " + fmt("%.2f", ratio) + " | 0.80 | " +
           (s.pass ? "pass" : "**FAIL**") + " |\n\nThe bench's rates (this machine, shared):\n\n```\n" + table + "```\n";
  return s;
}

// --- NHTSA Fig. 4.9 / 4.10 -------------------------------------------------------------------------

// The chapter's Fig. 4.9 and 4.10, as its text and figures give them (reference/seed-chapter4-autocast.txt).
const std::map<std::string, std::map<std::string, std::string>> kChapterFig49 = {
    {"left_turn", {{"single", "16.7% crash, 16.7% near miss"}, {"autocast", "100% safe"}}},
    {"overtaking", {{"single", "~20% safe, ~5% crash, ~20% near miss, rest deadlock"}, {"autocast", "all safe but ~5% boundary near misses"}}},
    {"red_light", {{"single", "75% crash, 25% near miss"}, {"autocast", "no crash, near misses at the 2 m boundary"}}},
};
const std::map<std::string, std::string> kChapterFig410 = {
    {"left_turn", "AutoCast 7.2-13.3 s"},
    {"overtaking", "Single 0.31 s at 20 km/h, 0 above; AutoCast 13.3 s at 20 km/h"},
    {"red_light", "Single 0 s"},
};

// The --quick grid: collider 30 km/h, delta -2..+2 s in 1 s steps (30 runs).
constexpr const char* kQuickSweep = R"toml(name = "validate_quick"
description = "autocast validate --quick: the NHTSA grid at 30 km/h, delta -2..+2 s in 1 s steps"
scenarios = ["overtaking", "left_turn", "red_light"]

[axes]
mode = ["single", "autocast"]
delta_s = [-2.0, -1.0, 0.0, 1.0, 2.0]

[fixed]
collider_speed_kmh = 30
)toml";

Section nhtsa_section(const Options& o, int jobs, const fs::path& files, const fs::path& work) {
  const bool quick = o.quick;
  const int repeat = quick ? 1 : o.repeat;
  Section s;
  s.title = "NHTSA scenarios against the chapter's Fig. 4.9 and 4.10";
  s.source = "AutoCast chapter 4, Fig. 4.9 (outcome shares per scenario and mode) and Fig. 4.10 (reaction time), "
             "`../shared/reference/seed-chapter4-autocast.txt`.";
  fs::path sweep_file = fs::path(AUTOCAST_SOURCE_DIR) / "scenarios/sweeps/nhtsa.toml";
  if (quick) {
    sweep_file = work / "validate_quick.toml";
    std::ofstream(sweep_file) << kQuickSweep;
  }
  const std::string reps = repeat == 1 ? "seed 1" : "seeds 1-" + std::to_string(repeat);
  s.setup = quick ? std::string("--quick: the three scenarios x Single / AutoCast at collider 30 km/h x delta_s -2..+2 s "
                                "in 1 s steps, seed 1 (30 runs; the full run is `scenarios/sweeps/nhtsa.toml` x 5 "
                                "repetitions, 1,530 runs).")
                  : "`autocast sweep scenarios/sweeps/nhtsa.toml --repeat " + std::to_string(repeat) +
                        "` (the three scenarios x Single / AutoCast x collider 20/30/40 km/h x delta_s -2..+2 s in 0.25 s "
                        "steps, " + reps + ": " + std::to_string(306 * repeat) + " runs), then `autocast report`.";
  s.tolerance = "AutoCast: no crash in any scenario (the chapter's claim); AutoCast's safe share >= Single's and its mean "
                "reaction time > Single's in every scenario. The class shares are compared, not checked: the set-ups "
                "differ (docs/scenarios.md)";
  fs::path db = work / "nhtsa.sqlite";
  if (!o.nhtsa_db.empty()) {
    db = o.nhtsa_db;
  } else {
    const std::string cmd = results::shell_quote(self_exe().string()) + " sweep " + results::shell_quote(sweep_file.string()) +
                            " --repeat " + std::to_string(repeat) + " --jobs " + std::to_string(jobs) + " --db " +
                            results::shell_quote(db.string()) + " 2>&1";
    const auto [code, out] = capture(cmd);
    if (code != 0) fail(kCommand, "the NHTSA sweep failed (exit " + std::to_string(code) + "): " + out, 1);
  }
  auto store = results::Store::open(db.string(), o.nhtsa_db.empty() ? results::Store::Mode::kExisting : results::Store::Mode::kReadOnly);
  if (!store.ok()) fail(kCommand, store.error(), 1);
  auto contents = results::load_contents(*store);
  if (!contents.ok()) fail(kCommand, contents.error(), 1);
  auto report = results::build_report(*contents);
  if (!report.ok()) fail(kCommand, report.error(), 1);
  auto written = results::write_report_files(*report, *contents, (files / "nhtsa").string());
  if (!written.ok()) fail(kCommand, written.error(), 1);
  if (!o.nhtsa_db.empty())  // what the store holds, not what the sweep would have run
    s.setup = "The runs of `" + fs::path(o.nhtsa_db).filename().string() + "` (`--nhtsa-db`, not run here): " +
              std::to_string(contents->runs.size()) + " runs of " + std::to_string(report->configs.size()) +
              " configurations, up to " + std::to_string(report->max_repetitions) +
              " repetitions each; the full grid is `autocast sweep scenarios/sweeps/nhtsa.toml --repeat 5` (1,530 runs).";

  // Each class's share with its 95% Wilson interval over all runs of the scenario x mode.
  std::ostringstream b;
  b << "Each share is over all runs of the scenario x mode (configurations x repetitions), with its 95% Wilson "
       "interval in brackets.\n\n"
       "| scenario | mode | runs | crash | near miss | deadlock | incomplete | safe | chapter (Fig. 4.9) |\n"
       "|---|---|---:|---:|---:|---:|---:|---:|---|\n";
  std::map<std::string, std::map<std::string, results::OutcomeCounts>> oc;
  for (const auto& o : report->outcomes) oc[o.scenario][o.mode] = o;
  for (const auto& g : report->groups) {
    std::map<std::string, std::string> kv(g.keys.begin(), g.keys.end());
    const std::string scenario = kv["scenario"], mode = kv["mode"];
    std::map<std::string, std::string> cell;
    for (const auto& c : g.classes)
      cell[c.outcome] = results::percent_with_interval(c.share, c.ci95);
    const auto ch = kChapterFig49.find(scenario);
    const std::string chapter = ch != kChapterFig49.end() && ch->second.count(mode) ? ch->second.at(mode) : "-";
    b << "| " << scenario << " | " << mode << " | " << g.runs << " | " << cell["crash"] << " | " << cell["near_miss"] << " | "
      << cell["deadlock"] << " | " << cell["incomplete"] << " | " << cell["safe"] << " | " << chapter << " |\n";
  }
  if (report->repetition_need) {
    const auto& need = *report->repetition_need;
    b << "\nWidest interval: +-" << fmt("%.1f", 100.0 * need.half_width) << " points (" << need.outcome << " of "
      << need.group << ", " << need.repetitions << " repetitions per configuration); " << (need.needed ? std::to_string(*need.needed) + " repetitions per configuration would bring every interval under +-" + fmt("%.0f", 100.0 * need.target) + " points"
                                                    : std::string("more repetitions than searched would be needed for +-") + fmt("%.0f", 100.0 * need.target) + " points")
      << ".\n";
  }
  // Mean reaction time per scenario x mode (over runs that have one), by speed as Fig. 4.10.
  std::map<std::string, std::map<std::string, std::pair<double, int>>> reaction;
  b << "\n| scenario | mode | collider km/h | runs with a reaction time | mean reaction (s) [95% t interval] | chapter (Fig. 4.10) |\n"
       "|---|---|---:|---:|---:|---|\n";
  for (const auto& r : report->by_speed) {
    if (r.reaction_mean_s) {
      auto& acc = reaction[r.scenario][r.mode];
      acc.first += *r.reaction_mean_s * r.with_reaction;
      acc.second += r.with_reaction;
    }
    const auto ch = kChapterFig410.find(r.scenario);
    b << "| " << r.scenario << " | " << r.mode << " | " << fmt("%.0f", r.collider_speed_kmh) << " | " << r.with_reaction
      << " | "
      << (r.reaction_mean_s ? fmt("%.2f", *r.reaction_mean_s) +
                                  (r.reaction_ci95 ? " [" + fmt("%.2f", r.reaction_ci95->low) + ", " + fmt("%.2f", r.reaction_ci95->high) + "]" : "")
                            : std::string("-"))
      << " | "
      << (ch != kChapterFig410.end() ? ch->second : "-") << " |\n";
  }
  b << "\n| check | scenario | ours | verdict |\n|---|---|---|---|\n";
  for (const auto& [name, modes] : oc) {
    const std::string scenario = name;  // a plain local: the lambda below captures it
    if (!modes.count("autocast") || !modes.count("single")) continue;
    const auto& a = modes.at("autocast");
    const auto& g = modes.at("single");
    auto row = [&](const std::string& check, bool ok, const std::string& ours) {
      s.pass = s.pass && ok;
      b << "| " << check << " | " << scenario << " | " << ours << " | " << (ok ? "pass" : "**FAIL**") << " |\n";
    };
    row("AutoCast never crashes", a.crash == 0, std::to_string(a.crash) + " of " + std::to_string(a.runs));
    row("AutoCast safe >= Single safe", a.fraction(results::Outcome::kSafe) >= g.fraction(results::Outcome::kSafe),
        pct(a.fraction(results::Outcome::kSafe)) + " vs " + pct(g.fraction(results::Outcome::kSafe)));
    const auto ra = reaction[scenario]["autocast"], rs = reaction[scenario]["single"];
    const double ma = ra.second ? ra.first / ra.second : 0.0, ms = rs.second ? rs.first / rs.second : 0.0;
    row("AutoCast reacts earlier than Single", ra.second > 0 && ma > ms, fmt("%.2f s", ma) + " vs " + fmt("%.2f s", ms));
  }
  b << "\n";
  for (const auto& png : written->pngs) {
    const std::string name = fs::path(png).filename().string();
    b << "![" << name << "](validation/nhtsa/" << name << ")\n\n";
  }
  if (!written->plot_note.empty()) b << "Figures not drawn: " << written->plot_note << "\n\n";
  b << "Runs: " << contents->runs.size() << " (" << results::format_builds(results::count_builds(contents->runs))
    << "); CSVs in `validation/nhtsa/`.\n";
  s.body = b.str();
  return s;
}

// --- SSM against SUMO's device ---------------------------------------------------------------------

Section ssm_section() {
  Section s;
  s.title = "Surrogate safety measures against SUMO's SSM device";
  s.source = "SUMO's own SSM device (`device.ssm`, measures TTC and PET) on the same trajectories.";
  s.setup = "`sim::ssm_crosscheck`: SUMO drives two cars through the intersection worlds' junction, one south to north, "
            "one west to east 1, 2 and 3 s later, both ignoring signals and each other; we measure on the same "
            "snapshots (oriented boxes, a 0.25 m raster). TTC is not compared: SUMO's crossing TTC uses the lanes' "
            "conflict area, ours the boxes.";
  s.tolerance = fmt("%.2f s", sim::kSsmCrossCheckPetTolS) + " PET";
  std::ostringstream b;
  b << "| collider later by | our PET (s) | SUMO's PET (s) | abs diff (s) | our min TTC (s) | SUMO's min TTC (s) | verdict |\n"
       "|---:|---:|---:|---:|---:|---:|---|\n";
  for (double delay : {1.0, 2.0, 3.0}) {
    auto r = sim::ssm_crosscheck(delay);
    if (!r.ok()) fail(kCommand, r.error(), 1);
    const bool have = r->sumo.pet_s.has_value() && std::isfinite(r->ours.pet_s);
    const double diff = have ? std::abs(r->ours.pet_s - *r->sumo.pet_s) : INFINITY;
    const bool ok = have && diff <= sim::kSsmCrossCheckPetTolS;
    s.pass = s.pass && ok;
    b << "| " << fmt("%.0f s", delay) << " | " << fmt("%.2f", r->ours.pet_s) << " | "
      << (r->sumo.pet_s ? fmt("%.2f", *r->sumo.pet_s) : std::string("none")) << " | " << fmt("%.2f", diff) << " | "
      << (std::isfinite(r->ours.min_ttc_s) ? fmt("%.2f", r->ours.min_ttc_s) : std::string("none")) << " | "
      << (r->sumo.min_ttc_s ? fmt("%.2f", *r->sumo.min_ttc_s) : std::string("none")) << " | " << (ok ? "pass" : "**FAIL**")
      << " |\n";
  }
  s.body = b.str();
  return s;
}

// ---------------------------------------------------------------------------------------------------

std::string verdict(const Section& s) {
  if (!s.ran) return "not compared";
  if (s.pass) return "pass";
  return s.gating ? "**FAIL**" : "outside (open, not gating)";
}

template <class F>
Section timed(F f) {
  const auto t0 = std::chrono::steady_clock::now();
  Section s = f();
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

std::string anchor(const std::string& title) {
  std::string a;
  for (char c : title) {
    if (std::isalnum(static_cast<unsigned char>(c))) a += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    else if (c == ' ' || c == '-') a += '-';
  }
  return a;
}

// " --only nhtsa --nhtsa-db FILE" as the report's command line shows them.
std::string only_args(const Options& o) {
  std::string out;
  for (const auto& n : o.only) out += (out.empty() ? " --only " : ",") + n;
  if (!o.nhtsa_db.empty()) out += " --nhtsa-db " + fs::path(o.nhtsa_db).filename().string();
  if (!o.quick && o.repeat != 5) out += " --repeat " + std::to_string(o.repeat);
  return out;
}

void run(const Options& o) {
  for (const auto& n : o.only)
    if (std::find(std::begin(kSectionNames), std::end(kSectionNames), n) == std::end(kSectionNames)) {
      std::string names;
      for (const char* k : kSectionNames) names += (names.empty() ? "" : ", ") + std::string(k);
      fail(kCommand, "--only " + n + ": unknown section (expected some of " + names + ")");
    }
  if (o.jobs < 0) fail(kCommand, "--jobs " + std::to_string(o.jobs) + ": expected >= 0 (0 = the cores)");
  const fs::path out(o.out);
  const fs::path files = out / "validation";
  std::error_code ec;
  fs::create_directories(files, ec);
  if (ec) fail(kCommand, "--out " + o.out + ": cannot create " + files.string() + " (" + ec.message() + ")");
  const fs::path work = fs::temp_directory_path() / ("autocast_validate_" + std::to_string(::getpid()));
  fs::remove_all(work, ec);
  fs::create_directories(work, ec);
  if (ec) fail(kCommand, "cannot create " + work.string() + " (" + ec.message() + ")", 1);
  const int jobs = o.jobs > 0 ? o.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const std::string build = build_source();
  const auto t0 = std::chrono::steady_clock::now();

  std::vector<Section> sections;
  auto add = [&](Section s) {
    std::fprintf(stderr, "validate: %-62s %s (%.0f s)\n", s.title.c_str(), verdict(s).c_str(), s.seconds);
    sections.push_back(std::move(s));
  };
  const auto wanted = [&](const char* name) { return o.only.empty() || std::find(o.only.begin(), o.only.end(), name) != o.only.end(); };
  if (wanted("pathloss")) add(timed([] { return pathloss_section(); }));
  if (wanted("80211p")) add(timed([&] { return ieee80211p_section(o.quick, files); }));
  if (wanted("mode4")) add(timed([&] { return mode4_section(o.quick, files); }));
  if (wanted("schedulers")) add(timed([&] { return scheduler_section(o.quick, files); }));
  if (wanted("lidar")) add(timed([&] { return lidar_section(o.quick); }));
  if (wanted("nhtsa")) add(timed([&] { return nhtsa_section(o, jobs, files, work); }));
  if (wanted("ssm")) add(timed([] { return ssm_section(); }));
  fs::remove_all(work, ec);
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  bool all = true;
  bool open = false;
  for (const auto& s : sections) {
    all = all && (s.pass || !s.ran || !s.gating);
    open = open || (s.ran && !s.pass && !s.gating);
  }
  std::ostringstream md;
  md << "# Validation against published results\n\n"
     << "Generated by `autocast validate" << (o.quick ? " --quick" : "") << only_args(o) << " --out DIR`; do not edit by hand.\n\n"
     << "- build: `" << build << "` (source commit; `-dirty`: tracked files differed from it), program version "
     << AUTOCAST_VERSION << "\n"
     << "- run: " << (o.quick ? "**--quick** (reduced sample sizes, stated per section; the full run is `autocast validate --out DIR`)"
                              : "full")
     << ", " << fmt("%.0f", total_s) << " s wall with " << jobs << " sweep workers\n"
     << "- verdict: " << (all ? "every gating comparison within its tolerance" : "**at least one comparison outside its tolerance**")
     << (open ? "; an open (not gating) comparison is outside its tolerance" : "") << "\n\n| comparison | verdict | tolerance | time (s) |\n|---|---|---|---:|\n";
  for (const auto& s : sections)
    md << "| [" << s.title << "](#" << anchor(s.title) << ") | " << verdict(s) << " | " << s.tolerance << " | " << fmt("%.0f", s.seconds) << " |\n";
  for (const auto& s : sections)
    md << "\n## " << s.title << "\n\n**Source.** " << s.source << "\n\n**Set-up.** " << s.setup << "\n\n**Tolerance.** "
       << s.tolerance << ". **Verdict:** " << verdict(s) << ".\n\n"
       << s.body;
  // Written whole or not at all.
  const fs::path target = out / "validation.md";
  const fs::path tmp = out / ".validation.md.tmp";
  {
    std::ofstream f(tmp);
    f << md.str();
    if (!f) fail(kCommand, "cannot write " + tmp.string(), 1);
  }
  fs::rename(tmp, target, ec);
  if (ec) fail(kCommand, "cannot write " + target.string() + " (" + ec.message() + ")", 1);
  std::printf("wrote %s: build %s, %s%s\n", target.c_str(), build.c_str(),
              all ? "every gating comparison within its tolerance" : "a comparison is outside its tolerance",
              open ? " (an open, not gating, comparison is outside its own)" : "");
  if (!all) fail(kCommand, "a comparison is outside its tolerance (see " + target.string() + ")", 1);
}

}  // namespace

void add_validate_command(CLI::App& app) {
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("validate", "Run every comparison with published results; write DIR/validation.md "
                                             "(exit 1 when one is outside its tolerance)");
  cmd->add_option("--out", o->out, "directory for validation.md and validation/ (figures, CSVs)")->required();
  cmd->add_flag("--quick", o->quick, "reduced sample sizes (a few minutes; what CI runs)");
  cmd->add_option("--repeat", o->repeat, "repetitions (seeds 1..N) of each NHTSA configuration in the full run")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--nhtsa-db", o->nhtsa_db,
                  "report the NHTSA section from this store of `sweep scenarios/sweeps/nhtsa.toml --repeat N` instead of "
                  "running the sweep")
      ->check(CLI::ExistingFile);
  cmd->add_option("--only", o->only, "run only these sections (comma list of pathloss, 80211p, mode4, schedulers, lidar, nhtsa, ssm)")
      ->delimiter(',');
  cmd->add_option("--jobs,-j", o->jobs, "worker processes of the NHTSA sweep (0 = the cores)")->capture_default_str();
  cmd->callback([o] { run(*o); });
}

}  // namespace autocast::tools
