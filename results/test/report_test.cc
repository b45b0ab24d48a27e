// Reports: outcome fractions, speed statistics, channel-study grouping, CSV files and plots.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "results/params.h"
#include "results/report.h"
#include "results/test/test_util.h"

namespace autocast::results {
namespace {

using testing_util::sample_result;
using testing_util::sample_run;
using testing_util::temp_path;

constexpr double kTol = 1e-12;

void add(StoreContents& c, const std::string& id, const std::string& scenario, const std::string& mode,
         const std::string& params, Outcome o, double closest, std::optional<double> reaction = std::nullopt,
         std::optional<double> reward = std::nullopt) {
  RunRecord run = sample_run(id, scenario, mode, params);
  RunResult res = sample_result(o, closest);
  res.reaction_time_s = reaction;
  res.reward_ratio = reward;
  c.runs.push_back(run);
  c.outcomes.push_back({run, res});
}

StoreContents chapter_like() {
  StoreContents c;
  add(c, "s1", "red_light", "single", R"({"collider_speed_kmh": 20})", Outcome::kCrash, 0.0, 0.1);
  add(c, "s2", "red_light", "single", R"({"collider_speed_kmh": 20})", Outcome::kNearMiss, 1.5, 0.3);
  add(c, "s3", "red_light", "single", R"({"collider_speed_kmh": 40})", Outcome::kCrash, 0.0);
  add(c, "s4", "red_light", "single", R"({"collider_speed_kmh": 40})", Outcome::kCrash, 0.0);
  add(c, "a1", "red_light", "autocast", R"({"collider_speed_kmh": 20})", Outcome::kSafe, 6.0, 9.0);
  add(c, "a2", "red_light", "autocast", R"({"collider_speed_kmh": 40})", Outcome::kSafe, 4.0, 7.0);
  add(c, "o1", "overtaking", "single", R"({"collider_speed_kmh": 20})", Outcome::kDeadlock, 3.0);
  RunRecord failed = sample_run("x1");
  failed.status = RunStatus::kFailed;
  c.runs.push_back(failed);
  return c;
}

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(Report, OutcomeFractionsPerScenarioAndMode) {
  auto rep = build_report(chapter_like());
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  EXPECT_EQ(rep->runs_total, 8);
  EXPECT_EQ(rep->runs_failed, 1);
  ASSERT_EQ(rep->outcomes.size(), 3u);
  // Sorted by scenario, then mode in the chapter's order (single before autocast).
  EXPECT_EQ(rep->outcomes[0].scenario, "overtaking");
  EXPECT_EQ(rep->outcomes[1].mode, "single");
  EXPECT_EQ(rep->outcomes[2].mode, "autocast");
  const OutcomeCounts& single = rep->outcomes[1];
  EXPECT_EQ(single.runs, 4);
  EXPECT_NEAR(single.fraction(Outcome::kCrash), 0.75, kTol);
  EXPECT_NEAR(single.fraction(Outcome::kNearMiss), 0.25, kTol);
  EXPECT_NEAR(single.fraction(Outcome::kSafe), 0.0, kTol);
  EXPECT_NEAR(rep->outcomes[2].fraction(Outcome::kSafe), 1.0, kTol);
  EXPECT_NEAR(rep->outcomes[0].fraction(Outcome::kDeadlock), 1.0, kTol);
  EXPECT_TRUE(rep->radio_params.empty());

  const std::string text = format_report_text(*rep);
  EXPECT_NE(text.find("75.0% ["), std::string::npos) << text;
  EXPECT_NE(text.find("red_light"), std::string::npos);
  EXPECT_NE(text.find(" from build 3f73eb4a1b2c ("), std::string::npos) << text;  // the build it summarises
}

TEST(Report, ReactionAndClosestBySpeed) {
  auto rep = build_report(chapter_like());
  ASSERT_TRUE(rep.ok());
  // overtaking/single/20, red_light/single/20, red_light/single/40, red_light/autocast/20, /40
  ASSERT_EQ(rep->by_speed.size(), 5u);
  const SpeedStats& s20 = rep->by_speed[1];
  EXPECT_EQ(s20.scenario, "red_light");
  EXPECT_EQ(s20.mode, "single");
  EXPECT_EQ(s20.collider_speed_kmh, 20.0);
  EXPECT_EQ(s20.runs, 2);
  EXPECT_EQ(s20.with_reaction, 2);
  EXPECT_NEAR(*s20.reaction_mean_s, 0.2, kTol);
  EXPECT_NEAR(*s20.reaction_min_s, 0.1, kTol);
  EXPECT_NEAR(*s20.reaction_max_s, 0.3, kTol);
  EXPECT_NEAR(*s20.closest_mean_m, 0.75, kTol);
  EXPECT_NEAR(*s20.closest_min_m, 0.0, kTol);
  const SpeedStats& s40 = rep->by_speed[2];
  EXPECT_EQ(s40.collider_speed_kmh, 40.0);
  EXPECT_EQ(s40.runs, 2);
  EXPECT_EQ(s40.with_reaction, 0);
  EXPECT_FALSE(s40.reaction_mean_s.has_value());
  // The mean's 95% t interval: 0.2 -+ t(1) s / sqrt(2) with s = 0.1 sqrt(2).
  ASSERT_TRUE(s20.reaction_ci95);
  EXPECT_NEAR(s20.reaction_ci95->low, 0.2 - 12.706 * 0.1, 1e-9);
  EXPECT_NEAR(s20.reaction_ci95->high, 0.2 + 12.706 * 0.1, 1e-9);
  EXPECT_FALSE(s40.reaction_ci95);  // no reaction time
  EXPECT_FALSE(rep->by_speed[3].closest_ci95);  // one run
}

// Shares with Wilson intervals per scenario x mode, and per any --by grouping; every class of every
// group carries share, ci95_low, ci95_high and n in the JSON.
TEST(Report, SharesWithWilsonIntervalsPerGroup) {
  auto rep = build_report(chapter_like());
  ASSERT_TRUE(rep.ok());
  ASSERT_EQ(rep->groups.size(), 3u);
  const GroupShares& single = rep->groups[1];
  ASSERT_EQ(single.keys.size(), 2u);
  EXPECT_EQ(single.keys[0], (std::pair<std::string, std::string>{"scenario", "red_light"}));
  EXPECT_EQ(single.keys[1].second, "single");
  EXPECT_EQ(single.runs, 4);
  EXPECT_EQ(single.configurations, 2);  // collider 20 and 40 km/h
  ASSERT_EQ(single.classes.size(), 5u);
  EXPECT_EQ(single.classes[0].outcome, "crash");
  EXPECT_EQ(single.classes[0].k, 3);
  EXPECT_EQ(single.classes[0].ci95, wilson_interval(3, 4));
  const std::string text = format_report_text(*rep);
  EXPECT_NE(text.find("75.0% [30.1, 95.4]"), std::string::npos) << text;
  EXPECT_NE(text.find("Widest interval +-"), std::string::npos) << text;
  EXPECT_NE(text.find("repetitions per configuration at the observed shares"), std::string::npos) << text;

  ReportGrouping by_speed;
  by_speed.by = {"collider_speed_kmh"};
  auto rep2 = build_report(chapter_like(), by_speed);
  ASSERT_TRUE(rep2.ok());
  ASSERT_EQ(rep2->groups.size(), 2u);
  EXPECT_EQ(rep2->groups[0].keys[0].second, "20");
  EXPECT_EQ(rep2->groups[0].runs, 4);  // s1, s2, a1, o1
  EXPECT_EQ(rep2->groups[1].keys[0].second, "40");
  // A key no run has takes its default, else "-".
  by_speed.by = {"radio.mac"};
  by_speed.param_defaults = {{"radio.mac", "\"tdma\""}};
  auto rep3 = build_report(chapter_like(), by_speed);
  ASSERT_TRUE(rep3.ok());
  ASSERT_EQ(rep3->groups.size(), 1u);
  EXPECT_EQ(rep3->groups[0].keys[0].second, "tdma");

  const auto json = nlohmann::json::parse(format_report_json(*rep));
  ASSERT_EQ(json["groups"].size(), 3u);
  for (const auto& g : json["groups"]) {
    ASSERT_EQ(g["classes"].size(), 5u) << g.dump();
    for (const auto& [name, c] : g["classes"].items())
      for (const char* field : {"share", "ci95_low", "ci95_high", "n"}) EXPECT_TRUE(c.contains(field)) << name << " " << field;
  }
  EXPECT_EQ(json["groups"][1]["scenario"], "red_light");
  EXPECT_NEAR(json["groups"][1]["classes"]["crash"]["ci95_low"].get<double>(), wilson_interval(3, 4).low, 1e-12);
}

// Repetitions: each configuration's class distribution over its seeds, and how many repetitions
// would bring the widest interval under +-5 points.
TEST(Report, ClassDistributionPerConfigurationOverRepetitions) {
  StoreContents c;
  const Outcome classes[] = {Outcome::kCrash, Outcome::kCrash, Outcome::kSafe, Outcome::kNearMiss, Outcome::kSafe};
  for (int seed = 1; seed <= 5; ++seed)
    for (const char* delta : {"-2", "0"}) {
      const std::string params = std::string(R"({"delta_s": )") + delta + R"(, "seed": )" + std::to_string(seed) + "}";
      add(c, std::string("r") + delta + "s" + std::to_string(seed), "red_light", "single", params,
          delta[0] == '-' ? classes[seed - 1] : Outcome::kSafe, 3.0);
      c.runs.back().seed = c.outcomes.back().run.seed = static_cast<std::uint64_t>(seed);
    }
  auto rep = build_report(c);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  EXPECT_EQ(rep->max_repetitions, 5);
  ASSERT_EQ(rep->configs.size(), 2u);
  EXPECT_EQ(rep->configs[0].label, "red_light single delta_s=-2");
  EXPECT_EQ(rep->configs[0].runs, 5);
  EXPECT_EQ(rep->configs[0].classes.at("crash"), 2);
  EXPECT_EQ(rep->configs[0].classes.at("near_miss"), 1);
  EXPECT_EQ(rep->groups[0].configurations, 2);
  ASSERT_TRUE(rep->repetition_need);
  // Widest: safe 7 of 10 (or crash 2 of 10); +-5 points at share 0.7 needs ~320 runs = 160 per configuration.
  EXPECT_EQ(rep->repetition_need->repetitions, 5);
  ASSERT_TRUE(rep->repetition_need->needed);
  const int needed = *rep->repetition_need->needed;
  const Interval at = wilson_interval(static_cast<int>(0.7 * 2 * needed), 2 * needed);
  EXPECT_LE((at.high - at.low) / 2, 0.05 + 1e-3);
  EXPECT_GT(needed, 100);
  const std::string text = format_report_text(*rep);
  EXPECT_NE(text.find("Class distribution per configuration"), std::string::npos) << text;
  EXPECT_NE(text.find("red_light single delta_s=-2"), std::string::npos) << text;
}

TEST(Report, ChannelStudyAgainstEachVaryingRadioParameter) {
  StoreContents c;
  // Nested and dotted keys are the same parameter; radio.mac is constant and not a study axis.
  add(c, "b10a", "left_turn", "autocast", R"({"radio": {"bandwidth_mbps": 10, "mac": "tdma"}})", Outcome::kSafe, 5, {}, 1.0);
  add(c, "b10b", "left_turn", "autocast", R"({"radio.bandwidth_mbps": 10, "radio.mac": "tdma"})", Outcome::kSafe, 5, {}, 0.9);
  add(c, "b2a", "left_turn", "autocast", R"({"radio.bandwidth_mbps": 2, "radio.mac": "tdma"})", Outcome::kCrash, 0, {}, 0.4);
  add(c, "b2b", "left_turn", "autocast", R"({"radio.bandwidth_mbps": 2, "radio.mac": "tdma"})", Outcome::kNearMiss, 1, {}, 0.6);
  auto rep = build_report(c);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  ASSERT_EQ(rep->radio_params, std::vector<std::string>{"radio.bandwidth_mbps"});
  ASSERT_EQ(rep->channel.size(), 2u);
  EXPECT_EQ(rep->channel[0].value, "2");  // numeric order: 2 before 10
  EXPECT_NEAR(rep->channel[0].crash_rate, 0.5, kTol);
  EXPECT_NEAR(rep->channel[0].near_miss_rate, 0.5, kTol);
  EXPECT_NEAR(*rep->channel[0].reward_ratio_mean, 0.5, kTol);
  EXPECT_EQ(rep->channel[1].value, "10");
  EXPECT_NEAR(rep->channel[1].crash_rate, 0.0, kTol);
  EXPECT_NEAR(*rep->channel[1].reward_ratio_mean, 0.95, kTol);
  EXPECT_NE(format_report_text(*rep).find("Channel study: radio.bandwidth_mbps"), std::string::npos);
}

TEST(Report, CrashRateByRateAndMacWithTheLowestCrashFreeRate) {
  StoreContents c;
  const auto run = [&](const char* id, const char* mac, double rate, Outcome o) {
    const std::string params = std::string(R"({"radio.mac": ")") + mac + R"(", "radio.rate_mbps": )" + std::to_string(rate) + "}";
    add(c, id, "red_light", "autocast", params, o, 3);
  };
  // tdma: crash-free from 2 Mbps up; csma: a crash-free 1 Mbps below a crashing 5 Mbps does not count.
  run("t1a", "tdma", 1, Outcome::kCrash);
  run("t1b", "tdma", 1, Outcome::kNearMiss);
  run("t2", "tdma", 2, Outcome::kSafe);
  run("t5", "tdma", 5, Outcome::kNearMiss);
  run("c1", "csma", 1, Outcome::kSafe);
  run("c5", "csma", 5, Outcome::kCrash);
  auto rep = build_report(c);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  ASSERT_EQ(rep->rate_mac.size(), 5u);
  EXPECT_EQ(rep->rate_mac[0].mac, "csma");  // by scenario, mode, mac, rate
  const RateMacPoint& t1 = rep->rate_mac[2];
  EXPECT_EQ(t1.mac, "tdma");
  EXPECT_DOUBLE_EQ(t1.rate_mbps, 1.0);
  EXPECT_EQ(t1.runs, 2);
  EXPECT_NEAR(t1.crash_rate(), 0.5, kTol);
  EXPECT_NEAR(t1.near_miss_rate(), 0.5, kTol);
  ASSERT_EQ(rep->zero_crash.size(), 2u);
  EXPECT_EQ(rep->zero_crash[0].mac, "csma");
  EXPECT_FALSE(rep->zero_crash[0].rate_mbps.has_value());
  EXPECT_EQ(rep->zero_crash[1].mac, "tdma");
  ASSERT_TRUE(rep->zero_crash[1].rate_mbps.has_value());
  EXPECT_DOUBLE_EQ(*rep->zero_crash[1].rate_mbps, 2.0);
  const std::string text = format_report_text(*rep);
  EXPECT_NE(text.find("Crash rate by data-plane rate and MAC"), std::string::npos);
  EXPECT_NE(text.find("  2 Mbps"), std::string::npos) << text;
  EXPECT_TRUE(build_report(chapter_like())->rate_mac.empty()) << "no rate axis, no table";

  if (!find_python("matplotlib").ok()) return;
  const std::string dir = std::filesystem::path(temp_path("x")).parent_path() / "report_rate_mac";
  std::filesystem::remove_all(dir);
  auto drawn = write_report_files(*rep, c, dir);
  ASSERT_TRUE(drawn.ok()) << drawn.error().message;
  const std::string png = dir + "/rate_mac.png";
  EXPECT_NE(std::find(drawn->pngs.begin(), drawn->pngs.end(), png), drawn->pngs.end());
  ASSERT_TRUE(std::filesystem::exists(png));
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  EXPECT_NE(read(dir + "/rate_mac.csv").find("red_light,autocast,tdma,1.000000,2,0.500000,0.500000\n"), std::string::npos);
}

TEST(Report, AttackRowsWithDetectionAndFalseRejection) {
  StoreContents c;
  EXPECT_TRUE(build_report(chapter_like())->attacks.empty()) << "no attack, no defence: no table";
  add(c, "n0", "red_light", "autocast", R"({"attack.kind": "none"})", Outcome::kSafe, 3);
  add(c, "n1", "red_light", "autocast", R"({"attack.kind": "none", "defense.plausibility": true})", Outcome::kSafe, 3);
  add(c, "p0", "red_light", "autocast", R"({"attack.kind": "phantom", "defense.plausibility": false})", Outcome::kDeadlock, 40);
  add(c, "p1", "red_light", "autocast", R"({"attack.kind": "phantom", "defense.plausibility": true})", Outcome::kSafe, 3);
  add(c, "p2", "left_turn", "autocast", R"({"attack.kind": "phantom", "defense.plausibility": true})", Outcome::kNearMiss, 1);
  c.outcomes[1].result.defense = DefenseCounts{0, 0, 100, 5};
  c.outcomes[3].result.defense = DefenseCounts{10, 9, 50, 0};
  c.outcomes[4].result.defense = DefenseCounts{10, 1, 50, 5};
  auto rep = build_report(c);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  // (kind, defence): none/off, none/on, phantom/off, phantom/on; each per scenario, then "all".
  std::vector<std::string> keys;
  for (const auto& a : rep->attacks) keys.push_back(a.kind + (a.defense ? "+" : "-") + a.scenario);
  EXPECT_EQ(keys, (std::vector<std::string>{"none-red_light", "none-all", "none+red_light", "none+all", "phantom-red_light",
                                            "phantom-all", "phantom+left_turn", "phantom+red_light", "phantom+all"}));
  const AttackRow& none_on = rep->attacks[3];
  EXPECT_FALSE(none_on.detection_rate().has_value());
  EXPECT_NEAR(*none_on.false_rejection(), 0.05, kTol);
  const AttackRow& phantom_on = rep->attacks[8];
  EXPECT_EQ(phantom_on.outcomes.runs, 2);
  EXPECT_EQ(phantom_on.outcomes.near_miss, 1);
  EXPECT_NEAR(*phantom_on.detection_rate(), 0.5, kTol);
  EXPECT_NEAR(*phantom_on.false_rejection(), 0.05, kTol);
  EXPECT_FALSE(rep->attacks[5].detection_rate().has_value()) << "no defence, no decisions";
  EXPECT_NE(format_report_text(*rep).find("Attacks and the plausibility defence"), std::string::npos);
}

TEST(Report, ChannelStudyAveragesObjectLossAndDeliveredOfScheduled) {
  StoreContents c;
  add(c, "lo_a", "red_light", "autocast", R"({"radio.mac": "csma"})", Outcome::kSafe, 5, {}, 0.5);
  add(c, "lo_b", "red_light", "autocast", R"({"radio.mac": "csma"})", Outcome::kSafe, 5, {}, 0.7);
  add(c, "hi", "red_light", "autocast", R"({"radio.mac": "tdma"})", Outcome::kSafe, 5, {}, 0.9);
  c.outcomes[0].result.object_loss_rate = 0.2;
  c.outcomes[1].result.object_loss_rate = 0.4;
  c.outcomes[0].result.delivered_scheduled_ratio = 0.6;
  c.outcomes[2].result.object_loss_rate = 0.0;
  auto rep = build_report(c);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  ASSERT_EQ(rep->channel.size(), 2u);
  EXPECT_EQ(rep->channel[0].value, "csma");
  EXPECT_NEAR(*rep->channel[0].object_loss_mean, 0.3, kTol);
  EXPECT_NEAR(*rep->channel[0].delivered_scheduled_mean, 0.6, kTol);  // runs without it do not count
  EXPECT_NEAR(*rep->channel[1].object_loss_mean, 0.0, kTol);
  EXPECT_FALSE(rep->channel[1].delivered_scheduled_mean);
}

TEST(Report, BadParamsNameTheRun) {
  StoreContents c;
  add(c, "broken", "left_turn", "single", "[1, 2]", Outcome::kSafe, 5);
  auto rep = build_report(c);
  ASSERT_FALSE(rep.ok());
  EXPECT_NE(rep.error().message.find("'broken'"), std::string::npos) << rep.error().message;
}

TEST(Report, CanonicalParamsIgnoreOrderNestingAndDroppedKeys) {
  auto a = canonical_params(R"({"b": 1, "radio": {"mcs": 3}, "program_version": "1"})", {"program_version"});
  auto b = canonical_params(R"({"radio.mcs": 3, "b": 1})", {"program_version"});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(*a, *b);
  EXPECT_NE(*a, *canonical_params(R"({"radio.mcs": 4, "b": 1})"));
  EXPECT_FALSE(canonical_params("3").ok());
}


TEST(Report, WritesCsvsAndPlots) {
  const std::string dir = std::filesystem::path(temp_path("x")).parent_path() / "report";
  std::filesystem::remove_all(dir);
  const StoreContents c = chapter_like();
  auto rep = build_report(c);
  ASSERT_TRUE(rep.ok());
  ReportOptions opt;
  opt.plots = false;
  auto files = write_report_files(*rep, c, dir, opt);
  ASSERT_TRUE(files.ok()) << files.error().message;
  EXPECT_EQ(files->csvs.size(), 7u);  // channel_need.csv too, a header only here
  const std::string outcomes = read(dir + "/outcomes.csv");
  // The counts and shares, then per class the Wilson interval (crash 3 of 4: 0.3006 .. 0.9544).
  EXPECT_NE(outcomes.find("red_light,single,4,3,1,0,0,0.750000,0.250000,0.000000,0.000000,3f73eb4a1b2c,0,0.000000,0.300642,0.954413,"),
            std::string::npos) << outcomes;
  const std::string groups = read(dir + "/groups.csv");
  EXPECT_NE(groups.find("scenario,mode,runs,configurations,crash,crash_ci95_low,crash_ci95_high,"), std::string::npos) << groups;
  const std::string runs = read(dir + "/runs.csv");
  EXPECT_NE(runs.find("param.collider_speed_kmh"), std::string::npos);
  EXPECT_NE(runs.find("s2,red_light,single,7,near_miss,1.500000"), std::string::npos) << runs;

  // With python3 + matplotlib present (tools/setup installs it) the script must draw the figures.
  if (!find_python("matplotlib").ok()) {
    auto again = write_report_files(*rep, c, dir);
    ASSERT_TRUE(again.ok());
    EXPECT_FALSE(again->plot_note.empty());
    return;
  }
  auto drawn = write_report_files(*rep, c, dir);
  ASSERT_TRUE(drawn.ok()) << drawn.error().message;
  EXPECT_TRUE(drawn->plot_note.empty()) << drawn->plot_note;
  ASSERT_GE(drawn->pngs.size(), 2u);
  for (const auto& png : drawn->pngs) {
    EXPECT_TRUE(std::filesystem::exists(png)) << png;
    EXPECT_GT(std::filesystem::file_size(png), 1000u) << png;
  }
}

// Awareness and the collective-perception figures against market penetration (issue 14 item 4):
// means per penetration, PRR pooled over runs bin by bin, the CSVs and the penetration plot.
TEST(Report, CollectivePerceptionByPenetration) {
  StoreContents c;
  const auto cp_run = [&](const std::string& id, double pen, double own, double comb, double cbr, std::int64_t sent,
                          std::int64_t received_near) {
    add(c, id, "sumocfg:city.sumocfg", "autocast", "{\"penetration\": " + std::to_string(pen) + "}", Outcome::kSafe, 10.0);
    RunResult& r = c.outcomes.back().result;
    r.awareness_ratio = AwarenessRatio{100.0, own, comb, 50};
    CollectivePerception cp;
    cp.objects_sent = sent;
    cp.vehicle_seconds = 10.0;
    cp.aoi_mean_ms = 40.0 + pen * 10;
    cp.cbr_mean = cbr;
    cp.conflicts = 2;
    cp.prr = {{0, 25, 10, received_near}, {200, 225, 4, 1}};
    r.collective_perception = cp;
  };
  cp_run("p3a", 0.3, 0.5, 0.6, 0.1, 20, 10);
  cp_run("p3b", 0.3, 0.7, 0.8, 0.3, 40, 8);
  cp_run("p10", 1.0, 0.6, 0.9, 0.5, 100, 9);
  auto rep = build_report(c);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  ASSERT_EQ(rep->awareness.size(), 2u);
  const AwarenessRow& low = rep->awareness[0];
  EXPECT_NEAR(low.penetration, 0.3, kTol);
  EXPECT_EQ(low.cp_runs, 2);
  EXPECT_NEAR(low.combined_mean, 0.7, kTol);
  EXPECT_NEAR(low.cbr_mean, 0.2, kTol);
  EXPECT_NEAR(low.objects_per_vehicle_s, 3.0, kTol);  // (2 + 4) / 2 objects per vehicle-second
  EXPECT_NEAR(low.conflicts, 2.0, kTol);
  ASSERT_EQ(low.prr.size(), 2u);
  EXPECT_EQ(low.prr[0], (PrrDistanceBin{0, 25, 20, 18}));  // pooled, not averaged
  const std::string text = format_report_text(*rep);
  EXPECT_NE(text.find("Collective perception"), std::string::npos) << text;
  EXPECT_NE(text.find("0.900"), std::string::npos) << text;  // p=0.3 PRR < 100 m: 18 of 20

  const std::string dir = std::filesystem::path(temp_path("x")).parent_path() / "report_cp";
  std::filesystem::remove_all(dir);
  ReportOptions opt;
  opt.plots = find_python("matplotlib").ok();
  auto files = write_report_files(*rep, c, dir, opt);
  ASSERT_TRUE(files.ok()) << files.error().message;
  const std::string aw = read(dir + "/awareness.csv");
  EXPECT_NE(aw.find("sumocfg:city.sumocfg,autocast,0.300000,100.000000,2,0.600000,0.700000,2,43.000000,0.200000,3.000000,2.000000"),
            std::string::npos) << aw;
  const std::string pr = read(dir + "/prr_distance.csv");
  EXPECT_NE(pr.find("sumocfg:city.sumocfg,autocast,1.000000,200.000000,225.000000,4,1,0.250000"), std::string::npos) << pr;
  if (opt.plots) {
    bool drawn = false;
    for (const auto& png : files->pngs) drawn = drawn || png.ends_with("awareness_penetration.png");
    EXPECT_TRUE(drawn);
  }
}

}  // namespace
}  // namespace autocast::results
