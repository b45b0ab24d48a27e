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

}  // namespace
}  // namespace autocast::sim
