// Any SUMO configuration in mode autocast (issue 14): a seeded share of SUMO's vehicles senses and
// takes part in AutoCast; the environmental awareness ratio rises with that share. The scenario is
// sim/test/data/junction: a signalised four-arm junction with flows from every arm.
#include <gtest/gtest.h>

#include <algorithm>

#include "scenarios/scenario.h"
#include "sim/run.h"

namespace autocast::sim {
namespace {

const std::string kCfg = std::string(AUTOCAST_SOURCE_DIR) + "/sim/test/data/junction/junction.sumocfg";

RunOutput run_at(const std::string& penetration, std::vector<std::string> extra = {}) {
  std::vector<std::string> sets = {"mode=autocast", "penetration=" + penetration, "seed=1", "timeout_s=20", "lidar.model=VLP-16"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  auto sc = scenarios::sumocfg_scenario(kCfg, sets);
  EXPECT_TRUE(sc) << sc.error().message;
  auto out = run_scenario(*sc);
  EXPECT_TRUE(out) << out.error().message;
  return std::move(*out);
}

TEST(Penetration, AwarenessRisesWithPenetrationAndEquippedSetsNest) {
  std::vector<double> combined;
  std::vector<std::string> previous;
  for (const char* p : {"0.1", "0.3", "0.6", "1.0"}) {
    const RunOutput out = run_at(p);
    ASSERT_TRUE(out.result.awareness_ratio) << "penetration " << p;
    const auto& a = *out.result.awareness_ratio;
    std::printf("penetration %s: %zu of %d equipped, own %.3f, with received %.3f (%lld samples), %zu deliveries\n", p,
                out.equipped.size(), out.departed, a.own, a.combined, a.samples, out.deliveries.size());
    EXPECT_LE(a.own, a.combined);
    EXPECT_EQ(out.rsus.size(), 1u);  // the one traffic-light junction
    // A vehicle drawn at a lower share is drawn at every higher one (one uniform per vehicle id).
    for (const auto& v : previous) EXPECT_TRUE(std::binary_search(out.equipped.begin(), out.equipped.end(), v)) << v << " at " << p;
    EXPECT_GT(out.equipped.size(), previous.size());
    previous = out.equipped;
    combined.push_back(a.combined);
  }
  for (std::size_t k = 1; k < combined.size(); ++k) EXPECT_GT(combined[k], combined[k - 1]) << "step " << k;
}

TEST(Penetration, EquippedTypesLimitsWhoIsEquipped) {
  const RunOutput out = run_at("1.0", {"equipped_types=truck", "timeout_s=10"});
  ASSERT_FALSE(out.equipped.empty());
  for (const auto& v : out.equipped) EXPECT_EQ(v.rfind("se.", 0), 0u) << v;  // the lorry flow
}

// The collective-perception figures of issue 14 item 4, measured on the same junction: with more
// equipped vehicles more objects go on air and the channel is busier; nothing is sent without sharing.
TEST(Penetration, CollectivePerceptionFiguresFollowTheLoad) {
  const RunOutput low = run_at("0.3", {"timeout_s=12"});
  const RunOutput high = run_at("1.0", {"timeout_s=12"});
  const RunOutput single = run_at("1.0", {"timeout_s=12", "mode=single"});
  for (const RunOutput* o : {&low, &high, &single}) ASSERT_TRUE(o->result.collective_perception);
  const auto& l = *low.result.collective_perception;
  const auto& h = *high.result.collective_perception;
  const auto& s = *single.result.collective_perception;
  std::printf("p=0.3: %.2f objects/vehicle/s, CBR %.3f, AoI %.1f ms (%lld), conflicts %lld\n", l.objects_per_vehicle_s(), l.cbr_mean,
              l.aoi_mean_ms, static_cast<long long>(l.aoi_samples), static_cast<long long>(l.conflicts));
  std::printf("p=1.0: %.2f objects/vehicle/s, CBR %.3f, AoI %.1f ms (%lld), conflicts %lld\n", h.objects_per_vehicle_s(), h.cbr_mean,
              h.aoi_mean_ms, static_cast<long long>(h.aoi_samples), static_cast<long long>(h.conflicts));
  for (const auto& b : h.prr) std::printf("  PRR %3.0f-%3.0f m: %.3f of %lld\n", b.lo_m, b.hi_m, double(b.received) / b.intended, static_cast<long long>(b.intended));
  EXPECT_GT(h.objects_sent, l.objects_sent);
  EXPECT_GT(h.cbr_mean, l.cbr_mean);
  EXPECT_GT(h.cbr_mean, 0.0);
  EXPECT_LE(h.cbr_max, 1.0);
  // An object is at least as old as one data-plane slot and no older than its frame period plus the
  // interval (10 Hz LiDAR, delivered within the 100 ms interval after the decision that scheduled it).
  EXPECT_GT(h.aoi_mean_ms, 0.0);
  EXPECT_LE(h.aoi_max_ms, 200.0 + 1e-6);
  ASSERT_FALSE(h.prr.empty());
  EXPECT_GT(*h.prr_between(0, 50), 0.9);  // a scheduled TDMA slot at short range is decoded
  // Over time: one row per decision interval, summing to the run's figures.
  ASSERT_GE(h.series.size(), 110u);  // 12 s of 100 ms intervals, from the first vehicle's arrival
  long long sent = 0, delivered = 0;
  for (const auto& row : h.series) {
    sent += row.objects_sent;
    delivered += row.objects_delivered;
    EXPECT_LE(row.awareness_own, row.awareness_combined + 1e-12) << row.t_s;
  }
  EXPECT_EQ(sent, h.objects_sent);
  EXPECT_EQ(delivered, h.aoi_samples);
  EXPECT_EQ(s.objects_sent, 0);
  EXPECT_EQ(s.cbr_mean, 0.0);
  EXPECT_TRUE(s.prr.empty());
  EXPECT_GT(s.cbr_samples, 0);
}

}  // namespace
}  // namespace autocast::sim
