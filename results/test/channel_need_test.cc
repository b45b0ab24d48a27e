#include "results/channel_need.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "results/report.h"
#include "results/test/test_util.h"

namespace autocast::results {
namespace {

using testing_util::sample_result;
using testing_util::sample_run;

struct Cell {
  const char* mode;
  const char* mac;
  double rate_mbps;
  const char* background;  // "false" or a flow in veh/h
  int crash, near_miss, safe;
};

// One OutcomeRow per run of each cell, with the parameters a sweep stores.
StoreContents contents_of(const std::vector<Cell>& cells, const std::string& scenario = "red_light") {
  StoreContents c;
  int id = 0;
  for (const Cell& cell : cells) {
    const std::string bg = std::string(cell.background) == "false"
                               ? R"("background": false, "background_veh_per_h": 2400)"
                               : std::string(R"("background": true, "background_veh_per_h": )") + cell.background;
    const std::string params = R"({"radio.mac": ")" + std::string(cell.mac) + R"(", "radio.rate_mbps": )" +
                               std::to_string(cell.rate_mbps) + ", " + bg + "}";
    const std::pair<Outcome, int> classes[] = {{Outcome::kCrash, cell.crash}, {Outcome::kNearMiss, cell.near_miss}, {Outcome::kSafe, cell.safe}};
    for (const auto& [o, k] : classes)
      for (int i = 0; i < k; ++i) {
        std::string run_id = "r";  // appended: GCC 12 reports "r" + std::string as overlapping (-Wrestrict)
        run_id += std::to_string(id++);
        OutcomeRow row{sample_run(run_id, scenario, cell.mode, params), sample_result(o)};
        c.runs.push_back(row.run);
        c.outcomes.push_back(row);
      }
  }
  return c;
}

std::vector<ChannelNeed> needs_of(const StoreContents& c, double alpha = 0.05) {
  auto rep = build_report(c, {{}, {}, alpha});
  EXPECT_TRUE(rep.ok()) << rep.error().message;
  return rep->channel_need;
}

TEST(ChannelNeed, KneeIsTheSmallestRateFromWhichEveryHigherRateMatchesTheReference) {
  const auto needs = needs_of(contents_of({
      {"autocast", "tdma", 0.01, "2400", 6, 2, 2},
      {"autocast", "tdma", 0.1, "2400", 1, 0, 9},   // one crash of ten: Fisher p = 0.5, safe 90% in [72, 100]
      {"autocast", "tdma", 1, "2400", 0, 0, 10},
      {"autocast", "tdma", 20, "2400", 0, 0, 10},
  }));
  ASSERT_EQ(needs.size(), 1u);
  const ChannelNeed& n = needs[0];
  EXPECT_EQ(n.scenario, "red_light");
  EXPECT_EQ(n.mac, "tdma");
  EXPECT_EQ(n.load_veh_per_h, 2400);
  EXPECT_EQ(n.reference_rate_mbps, 20);
  EXPECT_DOUBLE_EQ(n.min_rate_mbps, 0.1);
  ASSERT_TRUE(n.below_rate_mbps);
  EXPECT_DOUBLE_EQ(*n.below_rate_mbps, 0.01);
  ASSERT_EQ(n.rates.size(), 4u);
  EXPECT_TRUE(n.rates[0].crash_above);
  EXPECT_NEAR(n.rates[0].crash_p, fisher_greater(0, 10, 6, 10), 1e-12);
  EXPECT_FALSE(n.rates[0].safe_inside);
  EXPECT_NEAR(n.rates[1].crash_p, 0.5, 1e-12);
  EXPECT_TRUE(n.rates[1].passes());
  EXPECT_EQ(n.rates[1].safe.ci95, wilson_interval(9, 10));
}

TEST(ChannelNeed, SafeShareOutsideTheReferenceIntervalFailsWithoutAnyCrash) {
  // Near misses instead of safe passages: no crash rise, but the safe share leaves [72, 100].
  const auto needs = needs_of(contents_of({
      {"autocast", "sps", 0.05, "false", 0, 6, 4},
      {"autocast", "sps", 20, "false", 0, 0, 10},
  }));
  ASSERT_EQ(needs.size(), 1u);
  EXPECT_EQ(needs[0].load_veh_per_h, 0);  // background off: no load
  EXPECT_FALSE(needs[0].rates[0].crash_above);
  EXPECT_FALSE(needs[0].rates[0].safe_inside);
  EXPECT_EQ(needs[0].min_rate_mbps, 20);
  EXPECT_EQ(needs[0].below_rate_mbps, 0.05);
}

TEST(ChannelNeed, ASafeShareAboveTheReferenceIntervalIsNoNeedForMoreChannel) {
  // 2 of 10 safe at the reference ([6, 51]), all safe at 1 Mbps: better, so it passes (marked above).
  const auto needs = needs_of(contents_of({
      {"autocast", "tdma", 0.1, "false", 0, 10, 0},
      {"autocast", "tdma", 1, "false", 0, 0, 10},
      {"autocast", "tdma", 20, "false", 0, 8, 2},
  }));
  ASSERT_EQ(needs.size(), 1u);
  EXPECT_TRUE(needs[0].rates[1].safe_above);
  EXPECT_TRUE(needs[0].rates[1].passes());
  EXPECT_FALSE(needs[0].rates[0].passes());  // 0 of 10 safe is below [6, 51]
  EXPECT_EQ(needs[0].min_rate_mbps, 1);
}

TEST(ChannelNeed, MonotoneALuckyLowRateBelowAFailingOneIsNoKnee) {
  const auto needs = needs_of(contents_of({
      {"autocast", "csma", 0.01, "2400", 0, 0, 10},  // passes
      {"autocast", "csma", 0.1, "2400", 7, 0, 3},    // fails
      {"autocast", "csma", 1, "2400", 0, 0, 10},
      {"autocast", "csma", 20, "2400", 0, 0, 10},
  }));
  ASSERT_EQ(needs.size(), 1u);
  EXPECT_EQ(needs[0].min_rate_mbps, 1);
  EXPECT_EQ(needs[0].below_rate_mbps, 0.1);
}

TEST(ChannelNeed, KneeBelowTheGridWhenTheLowestRatePasses) {
  const auto needs = needs_of(contents_of({
      {"autocast", "tdma", 0.5, "4800", 0, 1, 4},
      {"autocast", "tdma", 20, "4800", 0, 1, 4},
  }));
  ASSERT_EQ(needs.size(), 1u);
  EXPECT_EQ(needs[0].min_rate_mbps, 0.5);
  EXPECT_FALSE(needs[0].below_rate_mbps);
}

TEST(ChannelNeed, GroupsPerMacAndLoadWithSingleOfTheSameLoadAsReference) {
  const auto needs = needs_of(contents_of({
      {"single", "tdma", 20, "2400", 8, 0, 2},
      {"single", "tdma", 20, "4800", 0, 0, 10},  // another load: not this group's reference
      {"autocast", "tdma", 0.01, "2400", 7, 0, 3},
      {"autocast", "tdma", 0.1, "2400", 1, 0, 9},
      {"autocast", "tdma", 20, "2400", 0, 0, 10},
      {"autocast", "sps", 0.1, "2400", 0, 0, 10},
      {"autocast", "sps", 20, "2400", 0, 0, 10},
      {"autocast", "tdma", 20, "4800", 0, 0, 10},  // one rate only: no row
  }));
  ASSERT_EQ(needs.size(), 2u);
  EXPECT_EQ(needs[0].mac, "sps");
  EXPECT_EQ(needs[1].mac, "tdma");
  const ChannelNeed& t = needs[1];
  ASSERT_TRUE(t.single_crash);
  EXPECT_EQ(t.single_runs, 10);
  EXPECT_EQ(t.single_crash->k, 8);
  // Single crashes in 8 of 10: AutoCast's 1 of 10 at 0.1 Mbps is significantly fewer, 7 of 10 at 0.01 not.
  EXPECT_LE(*t.rates[1].benefit_p, 0.05);
  EXPECT_GT(*t.rates[0].benefit_p, 0.05);
  ASSERT_TRUE(t.benefit_min_rate_mbps);
  EXPECT_EQ(*t.benefit_min_rate_mbps, 0.1);
  // A stricter level moves the benefit's edge up (1 vs 8 of 10 gives p ~ 0.003).
  const auto strict = needs_of(contents_of({
                                   {"single", "tdma", 20, "2400", 8, 0, 2},
                                   {"autocast", "tdma", 0.1, "2400", 1, 0, 9},
                                   {"autocast", "tdma", 20, "2400", 0, 0, 10},
                               }),
                               0.001);
  ASSERT_EQ(strict.size(), 1u);
  EXPECT_EQ(strict[0].benefit_min_rate_mbps, 20);
}

TEST(ChannelNeed, JsonRowsCarryTheMinimumRateAndItsIntervals) {
  const auto c = contents_of({
      {"autocast", "tdma", 0.01, "2400", 6, 2, 2},
      {"autocast", "tdma", 20, "2400", 0, 0, 10},
  });
  auto rep = build_report(c);
  ASSERT_TRUE(rep.ok());
  const auto j = nlohmann::json::parse(format_report_json(*rep));
  ASSERT_TRUE(j.contains("channel_need"));
  ASSERT_EQ(j["channel_need"].size(), 1u);
  const auto& row = j["channel_need"][0];
  EXPECT_EQ(row["min_rate_mbps"], 20.0);
  EXPECT_EQ(row["below_rate_mbps"], 0.01);
  EXPECT_EQ(row["mac"], "tdma");
  EXPECT_EQ(row["load_veh_per_h"], 2400.0);
  EXPECT_EQ(row["alpha"], 0.05);
  const Interval ref = wilson_interval(10, 10);
  EXPECT_DOUBLE_EQ(row["at_reference"]["safe"]["ci95_low"].get<double>(), ref.low);
  EXPECT_DOUBLE_EQ(row["at_min_rate"]["crash"]["ci95_high"].get<double>(), wilson_interval(0, 10).high);
  EXPECT_EQ(row["rates"].size(), 2u);
  EXPECT_FALSE(row["rates"][0]["passes"].get<bool>());
  // No rate axis, no rows.
  auto none = build_report(contents_of({{"autocast", "tdma", 20, "2400", 0, 0, 3}}));
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(nlohmann::json::parse(format_report_json(*none)).contains("channel_need"));
}

// A run whose RSU schedules, at t = 1.0 s, a far object ahead of the collider's cloud (sent by the
// occluder, its track 1 m from the collider), then smaller clouds of it later.
TEST(ChannelNeed, RunBytesAreTheColliderCloudWhenFirstScheduledForTheEgo) {
  OutcomeRow run{sample_run("k1", "red_light", "autocast"), sample_result(Outcome::kSafe)};
  run.result.aware_shared_s = 1.1;
  run.result.aware_own_s = 2.5;
  run.result.reaction_time_s = 2.0;  // last moment to brake: 3.1 s
  std::vector<SeriesRow> series;
  for (int i = 0; i <= 200; ++i) series.push_back({i * 0.02, "collider", 10.0 * i * 0.02, 0.0, 0.0, 10.0});
  const auto at = [](double t) { return 10.0 * t; };  // the collider's x
  std::vector<ScheduleRow> sched = {
      {0.9, 0, "occluder", 7, {"ego"}, 1.0},             // far from the collider
      {1.0, 0, "occluder", 3, {"ego", "bg1"}, 1.0},      // ahead of it, far
      {1.0, 1, "occluder", 5, {"ego"}, 1.0},             // the collider's cloud
      {1.0, 2, "bg1", 9, {"occluder"}, 1.0},             // after it
      {2.0, 0, "occluder", 5, {"ego"}, 1.0},             // smaller, before the last moment to brake
      {3.5, 0, "occluder", 5, {"ego"}, 1.0},             // after it: not counted
      {1.5, 0, "bg1", 5, {"occluder"}, 1.0},             // the collider, but not for the ego
  };
  std::vector<DeliveryRow> del = {
      {0.9, "occluder", "ego", 7, 900, true, 12.0, at(0.9) + 40.0, 0.0},
      {1.0, "occluder", "ego", 3, 1000, true, 5.0, 50.0, 50.0},
      {1.0, "occluder", "ego", 5, 480, true, 31.5, at(1.0) + 1.0, 0.0},
      {1.0, "bg1", "occluder", 9, 240, true, 60.0, 0.0, 30.0},
      {2.0, "occluder", "ego", 5, 240, false, std::nullopt, at(2.0), 1.0},
      {3.5, "occluder", "ego", 5, 24, true, 3.0, at(3.5), 0.0},
      {1.5, "bg1", "occluder", 5, 120, true, 3.0, at(1.5), 0.0},
  };
  const auto b = knee_run_bytes(run, sched, del, series);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->need_s, 1.0);
  EXPECT_EQ(b->bytes, 480);
  EXPECT_EQ(b->frame, 1);
  EXPECT_EQ(b->before_bytes, 1000);
  EXPECT_EQ(b->interval_bytes, 1720);
  ASSERT_TRUE(b->latency_ms);
  EXPECT_EQ(*b->latency_ms, 31.5);
  ASSERT_TRUE(b->last_brake_s);
  EXPECT_NEAR(*b->last_brake_s, 3.1, 1e-12);
  EXPECT_EQ(b->min_bytes, 240);
  EXPECT_EQ(b->max_bytes, 480);
  EXPECT_EQ(b->last_bytes, 240);  // at 2.0 s; the 24 B cloud at 3.5 s came after the last moment to brake
  // Delivered to the ego: 480 B at 1.0 s (arrives 1.0315 s) and 24 B at 3.5 s, after its own sighting
  // at 2.5 s; the 240 B cloud at 2.0 s was lost.
  EXPECT_EQ(b->largest_delivered, 480);
  ASSERT_TRUE(b->last_shared_s);
  EXPECT_NEAR(*b->last_shared_s, 1.0315, 1e-12);
  // Own sighting at 2.5 s, lifetime 1.5 s: clouds scheduled for the ego in [1.0, 2.5] are 480 and 240 B.
  EXPECT_EQ(b->bridge_bytes, 240);
  EXPECT_EQ(knee_run_bytes(run, sched, del, series, 0.2)->bridge_bytes, std::nullopt);
  // Nothing of the collider scheduled for the ego: no bytes.
  EXPECT_FALSE(knee_run_bytes(run, {sched[0], sched[1]}, del, series));
  // Without positions (a store older than schema 9) no object can be told to be the collider's.
  for (auto& d : del) d.x_m.reset();
  EXPECT_FALSE(knee_run_bytes(run, sched, del, series));
}

TEST(ChannelNeed, ReasonFromAStoreComparesTheRatesWithTheKnee) {
  const std::string path = testing_util::temp_path("need.sqlite");
  auto store = Store::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  const std::string params_lo = R"({"radio.mac": "tdma", "radio.rate_mbps": 0.05, "background": false, "radio.frames": 4, "interval_ms": 100})";
  const std::string params_hi = R"({"radio.mac": "tdma", "radio.rate_mbps": 20, "background": false, "radio.frames": 4, "interval_ms": 100})";
  std::vector<SeriesRow> series;
  for (int i = 0; i <= 100; ++i) series.push_back({i * 0.02, "collider", 0.0, 0.0, 0.0, 0.0});
  for (int i = 0; i < 2; ++i) {
    auto lo = sample_run("lo" + std::to_string(i), "red_light", "autocast", params_lo);
    ASSERT_TRUE(store->write_run(lo, sample_result(Outcome::kCrash)).ok());
    auto hi = sample_run("hi" + std::to_string(i), "red_light", "autocast", params_hi);
    RunResult r = sample_result(Outcome::kSafe);
    r.aware_shared_s = 0.6;
    r.reaction_time_s = 1.4;  // the ego had 2.0 - 0.5 = 1.5 s from the first need
    const std::vector<ScheduleRow> sched = {{0.5, 0, "occluder", 4, {"ego"}, 1.0}, {0.5, 1, "occluder", 5, {"ego"}, 1.0}};
    const std::vector<DeliveryRow> del = {{0.5, "occluder", "ego", 4, 2400, true, 2.0, 30.0, 0.0},
                                          {0.5, "occluder", "ego", 5, 1200, true, 40.0, 0.5, 0.0}};
    ASSERT_TRUE(store->write_run(hi, r, series, sched, del).ok());
  }
  auto contents = load_contents(*store);
  ASSERT_TRUE(contents.ok());
  auto rep = build_report(*contents);
  ASSERT_TRUE(rep.ok());
  ASSERT_TRUE(explain_report(*store, *contents, *rep).ok());
  ASSERT_EQ(rep->channel_need.size(), 1u);
  const ChannelNeed& n = rep->channel_need[0];
  EXPECT_EQ(n.min_rate_mbps, 20);
  ASSERT_TRUE(n.reason);
  const KneeReason& why = *n.reason;
  EXPECT_EQ(why.runs, 2);
  EXPECT_EQ(why.runs_total, 2);
  EXPECT_EQ(why.bytes, 1200);
  EXPECT_EQ(why.points, 50);
  EXPECT_EQ(why.before_bytes, 2400);
  ASSERT_TRUE(why.time_had_s);
  EXPECT_NEAR(*why.time_had_s, 1.5, 1e-9);
  EXPECT_NEAR(*why.alone_in_time_mbps, 8.0 * 1200 / 1.5 / 1e6, 1e-12);
  EXPECT_NEAR(*why.with_before_in_time_mbps, 8.0 * 3600 / 1.5 / 1e6, 1e-12);
  EXPECT_NEAR(why.fits_frame_mbps, 8.0 * 1200 * 4 / 0.1 / 1e6, 1e-12);  // 0.384 Mbps: inside (0.05, 20]
  EXPECT_EQ(why.last_bytes, 1200);
  EXPECT_EQ(why.fits_frame_last_mbps, why.fits_frame_mbps);
  // Per rate: the reference runs received the collider's 1200 B cloud; the 0.05 Mbps runs nothing.
  EXPECT_EQ(n.rates[1].shared_runs, 2);
  EXPECT_EQ(n.rates[1].largest_delivered_bytes, 1200);
  EXPECT_FALSE(n.rates[1].blind_s);  // the ego's own sensors never saw it here
  EXPECT_EQ(n.rates[0].shared_runs, 0);
  const auto j = nlohmann::json::parse(format_report_json(*rep));
  EXPECT_EQ(j["channel_need"][0]["reason"]["fits_frame_vs_knee"], "inside");
  EXPECT_EQ(j["channel_need"][0]["reason"]["alone_in_time_vs_knee"], "below");
  EXPECT_NE(format_report_text(*rep).find("Why there"), std::string::npos);
}

}  // namespace
}  // namespace autocast::results
