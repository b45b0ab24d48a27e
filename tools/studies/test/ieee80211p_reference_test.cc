// 802.11p CSMA/CA against published simulation results (tools/studies/ieee80211p_reference.h): the
// highway study configured like Sepulcre et al. 2021 must give PDR within 0.05 of their simulation at
// every 50 m from 25 to 375 m, seeds 1-4 pooled. Fixed seeds, deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tools/studies/highway_study.h"
#include "tools/studies/ieee80211p_reference.h"

namespace autocast::radio {
namespace {

constexpr int kSeeds = 4;

std::vector<PdrPoint> compare(const Sepulcre2021Config& c, const std::vector<std::string>& extra = {}) {
  auto rows = compare_with_sepulcre2021(sepulcre2021_data_file(AUTOCAST_SOURCE_DIR), c, kSeeds, extra);
  EXPECT_TRUE(rows.ok()) << (rows.ok() ? "" : rows.error().message);
  return rows.ok() ? *rows : std::vector<PdrPoint>{};
}

class Sepulcre2021 : public ::testing::TestWithParam<Sepulcre2021Config> {};

TEST_P(Sepulcre2021, PdrWithin005OfTheirSimulationFrom25To375m) {
  const Sepulcre2021Config c = GetParam();
  const auto rows = compare(c);
  ASSERT_EQ(rows.size(), 8u);
  for (const PdrPoint& p : rows) {
    EXPECT_NEAR(p.ours, p.theirs, kSepulcre2021TolPdr)
        << c.density_veh_per_m << " veh/m, " << c.rate_hz << " Hz, " << c.payload_bytes << " B at " << p.distance_m << " m";
    std::printf("%.2f veh/m %d Hz %d B  %3d m  ours %.3f  theirs %.3f  %+.3f\n", c.density_veh_per_m, c.rate_hz,
                c.payload_bytes, p.distance_m, p.ours, p.theirs, p.ours - p.theirs);
  }
}

INSTANTIATE_TEST_SUITE_P(Published, Sepulcre2021, ::testing::ValuesIn(sepulcre2021_configs()));

// The comparison can fail: without the receiver lock and with the logistic PER curve (the model
// before this one) the same study is more than 0.05 above their simulation somewhere.
// And the segment decoding matters: with one SINR per frame and every overlapping frame at full power
// (csma_per_over_segments=false), the busiest configuration is more than 0.05 below theirs.
TEST(Sepulcre2021Discriminates, WholeFrameInterferenceIsOutsideTheToleranceAt25Hz) {
  double worst = 0.0;
  for (const PdrPoint& p : compare({0.12, 25, 190}, {"csma_per_over_segments=false"}))
    worst = std::max(worst, std::abs(p.ours - p.theirs));
  EXPECT_GT(worst, kSepulcre2021TolPdr);
}

TEST(Sepulcre2021Discriminates, PreLockModelIsOutsideTheTolerance) {
  double worst = 0.0;
  for (const PdrPoint& p : compare({0.06, 10, 500}, {"csma_receiver_lock=false", "per_model=logistic"}))
    worst = std::max(worst, std::abs(p.ours - p.theirs));
  EXPECT_GT(worst, kSepulcre2021TolPdr);
}

// The comparison takes its receiver the way a scenario run does: per_model=auto, which for csma is
// Goubet et al.'s table (the same PDR, packet for packet, as per_model=goubet set by hand) and for
// the LTE MACs the logistic curve.
TEST(Sepulcre2021ScenarioPath, AutoIsTheScenarioReceiver) {
  const auto settings = sepulcre2021_settings({0.06, 10, 190}, 1);
  EXPECT_NE(std::find(settings.begin(), settings.end(), "per_model=auto"), settings.end());
  const auto prr = [&](const std::vector<std::string>& extra) {
    HighwayStudyConfig hc;
    for (const auto& s : settings) EXPECT_TRUE(apply_setting(hc, s).ok()) << s;
    for (const auto& s : extra) EXPECT_TRUE(apply_setting(hc, s).ok()) << s;
    hc.duration_s = 1.5;
    auto res = run_highway_study(hc);
    EXPECT_TRUE(res.ok()) << (res.ok() ? "" : res.error().message);
    return res.ok() ? res->prr : std::vector<PrrBin>{};
  };
  const auto by_auto = prr({}), goubet = prr({"per_model=goubet"}), logistic = prr({"per_model=logistic"});
  ASSERT_FALSE(by_auto.empty());
  for (std::size_t i = 0; i < by_auto.size(); ++i) EXPECT_EQ(by_auto[i].received, goubet[i].received) << i;
  bool differs = false;
  for (std::size_t i = 0; i < by_auto.size() && i < logistic.size(); ++i) differs = differs || by_auto[i].received != logistic[i].received;
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace autocast::radio
