// `autocast channel pathloss` (median path loss per distance for one model and state) and
// `autocast channel-study` (highway beaconing study: PRR vs distance, stored in SQLite, plotted).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "tools/studies/highway_study.h"
#include "radio_models/pathloss.h"
#include "results/channel_log.h"
#include "results/report.h"
#include "sim/core/rng.h"
#include "tools/cli_util.h"
#include "tools/commands.h"

namespace autocast::tools {
namespace {

// "10,20,50" -> numbers; every entry must be a finite number.
std::vector<double> parse_distances(const std::string& s) {
  std::vector<double> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(d))
      fail("channel pathloss", "--distances: '" + item + "' is not a number (expected e.g. 10,20,50)");
    if (d <= 0.0) fail("channel pathloss", "--distances: " + item + " m must be > 0");
    out.push_back(d);
  }
  if (out.empty()) fail("channel pathloss", "--distances: expected at least one distance, e.g. 10,20,50");
  return out;
}

struct PathlossOptions {
  std::string model;
  std::string state = "los";
  std::string distances;
  double freq_ghz = 5.9;
  double b1_env_height_m = 1.0;
  bool json = false;
};

void run_pathloss(const PathlossOptions& o) {
  const char* cmd = "channel pathloss";
  auto model = radio::parse_pathloss_model(o.model);
  if (!model) fail(cmd, "--model: " + model.error().message);
  auto state = radio::parse_link_state(o.state);
  if (!state) fail(cmd, "--state: " + state.error().message);
  const std::vector<double> d = parse_distances(o.distances);
  radio::PathLossParams p;
  p.freq_ghz = o.freq_ghz;
  p.b1_environment_height_m = o.b1_env_height_m;
  if (auto st = radio::validate(p); !st) fail(cmd, st.error());
  std::vector<double> pl;
  for (double x : d) {
    auto v = radio::median_pathloss_db(*model, *state, x, p);
    if (!v) fail(cmd, v.error());
    pl.push_back(*v);
  }
  if (o.json) {
    nlohmann::json j;
    j["distances_m"] = d;
    j["pathloss_db"] = pl;
    std::cout << j.dump() << "\n";
    return;
  }
  std::printf("# %s %s, %.3f GHz, median (no shadowing; NLOSv adds the mean blocker loss)\n",
              radio::pathloss_model_name(*model), radio::link_state_name(*state), o.freq_ghz);
  std::printf("%12s %12s\n", "distance_m", "pathloss_db");
  for (std::size_t i = 0; i < d.size(); ++i) std::printf("%12.2f %12.2f\n", d[i], pl[i]);
}

struct StudyOptions {
  std::vector<std::string> sets;
  std::string db;
  std::string png;
  bool json = false;
};

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

void run_study(const StudyOptions& o) {
  const char* cmd = "channel-study";
  radio::HighwayStudyConfig cfg;
  for (const auto& s : o.sets) {
    if (auto st = radio::apply_setting(cfg, s); !st) fail(cmd, st.error());
  }
  nlohmann::json params = nlohmann::json::object();
  for (const auto& [k, v] : radio::study_parameters(cfg)) params[k] = v;
  const std::string params_text = params.dump();
  const std::string id = hex64(fnv1a64(params_text));

  auto res = radio::run_highway_study(cfg);
  if (!res) fail(cmd, res.error());

  nlohmann::json summary;
  summary["vehicles"] = res->vehicles;
  summary["packets"] = res->packets;
  summary["channel_busy_ratio"] = res->channel_busy_ratio;
  summary["subchannels_per_packet"] = res->subchannels_per_packet;
  summary["latency_ms"] = {{"count", res->latency.count}, {"mean", res->latency.mean_ms}, {"p50", res->latency.p50_ms},
                           {"p95", res->latency.p95_ms}, {"max", res->latency.max_ms}};
  nlohmann::json prr = nlohmann::json::array();
  for (const auto& b : res->prr)
    prr.push_back({{"lo_m", b.lo_m}, {"hi_m", b.hi_m}, {"prr", b.prr()}, {"intended", b.intended}, {"received", b.received}});

  if (!o.db.empty()) {
    results::ChannelStudyRecord rec;
    rec.study_id = id;
    rec.parameters_json = params_text;
    rec.summary_json = summary.dump();
    rec.packets.reserve(res->log.size());
    for (const auto& r : res->log)
      rec.packets.push_back({r.tx_id, r.sender, r.receiver, r.distance_m, r.sinr_db, r.delivered});
    for (const auto& b : res->prr) rec.prr.push_back({b.lo_m, b.hi_m, b.prr(), b.intended, b.received});
    if (auto st = results::write_channel_study(o.db, rec); !st) fail(cmd, st.error(), 1);
  }
  nlohmann::json out;
  out["study_id"] = id;
  out["parameters"] = params;
  out["summary"] = summary;
  out["prr"] = prr;

  if (!o.png.empty()) {
    const std::string script = std::string(AUTOCAST_SOURCE_DIR) + "/tools/plots/channel.py";
    const auto py = results::find_python("matplotlib");
    if (!py) fail(cmd, py.error(), 1);
    const std::string command = results::shell_quote(*py) + " " + results::shell_quote(script) + " --json - --out " +
                                results::shell_quote(o.png);
    FILE* p = popen(command.c_str(), "w");
    if (!p) fail(cmd, "cannot run " + command, 1);
    const std::string text = out.dump();
    std::fwrite(text.data(), 1, text.size(), p);
    if (pclose(p) != 0) fail(cmd, "plot script failed: " + command, 1);
  }

  if (o.json) {
    std::cout << out.dump(2) << "\n";
    return;
  }
  std::printf("# channel-study %s: %s MAC, %d vehicles, %lld packets measured, CBR %.3f, latency mean %.1f ms (p95 %.1f)\n",
              id.c_str(), params["mac"].get<std::string>().c_str(), res->vehicles, static_cast<long long>(res->packets),
              res->channel_busy_ratio, res->latency.mean_ms, res->latency.p95_ms);
  std::printf("%10s %10s %8s %10s %10s\n", "lo_m", "hi_m", "prr", "intended", "received");
  for (const auto& b : res->prr)
    std::printf("%10.0f %10.0f %8.4f %10lld %10lld\n", b.lo_m, b.hi_m, b.prr(), static_cast<long long>(b.intended),
                static_cast<long long>(b.received));
  if (!o.db.empty()) std::printf("# stored in %s (study_id %s)\n", o.db.c_str(), id.c_str());
  if (!o.png.empty()) std::printf("# plot: %s\n", o.png.c_str());
}

}  // namespace

void add_channel_commands(CLI::App& app) {
  auto* channel = app.add_subcommand("channel", "V2X channel models (TR 37.885 / TR 36.885)");
  channel->require_subcommand(1);
  auto po = std::make_shared<PathlossOptions>();
  auto* pl = channel->add_subcommand("pathloss", "median path loss (dB) per distance for one model and link state");
  pl->add_option("--model", po->model, "tr37885-highway, tr37885-urban, tr36885-b1 or freespace")->required();
  pl->add_option("--state", po->state, "los, nlosv or nlos (default los)");
  pl->add_option("--distances", po->distances, "comma-separated distances in m, e.g. 10,20,50")->required();
  pl->add_option("--freq-ghz", po->freq_ghz, "carrier frequency in GHz (default 5.9)");
  pl->add_option("--b1-env-height-m", po->b1_env_height_m,
                 "WINNER+ B1 environment height: h' = 1.5 m - this (default 1.0 -> h' = 0.5 m)");
  pl->add_flag("--json", po->json, "print {\"distances_m\": [...], \"pathloss_db\": [...]}");
  pl->callback([po] { run_pathloss(*po); });

  auto so = std::make_shared<StudyOptions>();
  auto* st = app.add_subcommand("channel-study", "highway beaconing study: PRR vs distance (TR 36.885 definition)");
  std::string keys;
  for (const auto& k : radio::study_keys()) {
    if (!keys.empty()) keys.append(", ");
    keys.append(k);
  }
  st->add_option("--set", so->sets, "key=value (repeatable); keys: " + keys);
  st->add_option("--db", so->db, "SQLite file to store the study, its per-packet log and PRR rows");
  st->add_option("--png", so->png, "plot PRR vs distance into this PNG (tools/plots/channel.py)");
  st->add_flag("--json", so->json, "print the result as JSON");
  st->callback([so] { run_study(*so); });
}

}  // namespace autocast::tools
