// PER curves through the channel.md §2b crossing points, threshold model, SINR/noise, 802.11p
// durations and LTE-V2X transport block sizes.
#include <gtest/gtest.h>

#include <cmath>

#include "radio_models/link_budget.h"
#include "radio_models/per.h"
#include "radio_models/phy.h"

namespace autocast::radio {
namespace {

// The fitted logistic reaches each reference PER (90/50/10/1 %) within 0.2 dB of the reference SINR.
TEST(Per, LogisticPassesThroughReferenceCrossings) {
  constexpr double kTolDb = 0.2;
  for (const PerReference& r : per_reference_table()) {
    const LogisticPer c = fit_logistic(r);
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(c.sinr_for_per(kPerCrossings[i]), r.sinr_db[i], kTolDb)
          << radio_tech_name(r.tech) << " MCS" << r.mcs << " " << per_scenario_name(r.scenario) << " PER " << kPerCrossings[i];
      // And the forward direction: PER at the reference SINR is within a factor of the target.
      const double p = c.per(r.sinr_db[i]);
      EXPECT_GT(p, 0.5 * kPerCrossings[i]);
      EXPECT_LT(p, std::min(1.0, 1.6 * kPerCrossings[i]));
    }
    EXPECT_NEAR(c.per(r.sinr_db[1]), 0.5, 1e-12);
    EXPECT_GT(c.per(-30.0), 0.999);
    EXPECT_LT(c.per(40.0), 1e-6);
  }
}

TEST(Per, ModelLookup) {
  auto lte7 = PerModel::logistic(RadioTech::kLteV2x, 7);
  ASSERT_TRUE(lte7.ok());
  EXPECT_NEAR(lte7->per(2.0), 0.5, 1e-12);
  auto nlos = PerModel::logistic(RadioTech::kLteV2x, 7, PerScenario::kHighwayNlos);
  EXPECT_NEAR(nlos->per(5.7), 0.5, 1e-12);
  auto fallback = PerModel::logistic(RadioTech::kLteV2x, 9, PerScenario::kUrbanLos);
  EXPECT_NEAR(fallback->per(7.6), 0.5, 1e-12);
  auto missing = PerModel::logistic(RadioTech::kIeee80211p, 7);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("0,2,4"), std::string::npos) << missing.error().message;
}

TEST(Per, ThresholdModels) {
  const struct { int mcs; double db; } k11p[] = {{0, 4.1}, {2, 6.5}, {7, 22.0}};
  for (auto c : k11p) {
    auto m = PerModel::threshold_80211p(c.mcs);
    ASSERT_TRUE(m.ok());
    EXPECT_DOUBLE_EQ(m->per(c.db + 0.01), 0.0);
    EXPECT_DOUBLE_EQ(m->per(c.db - 0.01), 1.0);
  }
  EXPECT_FALSE(PerModel::threshold_80211p(8).ok());
  // LTE: 190 B on 18 PRB: eta = 1520 / (1e-3 * 18 * 180e3) = 0.4691; 2^(eta/0.37) - 1 = 1.4079 -> 1.486 dB.
  auto lte = PerModel::threshold_lte(190, 18);
  ASSERT_TRUE(lte.ok());
  EXPECT_NEAR(lte->threshold_db(), 1.486, 0.005);
  EXPECT_FALSE(PerModel::threshold_lte(190, 0).ok());
}

TEST(LinkBudget, NoiseAndSinr) {
  EXPECT_NEAR(thermal_noise_dbm(10e6, 9.0), -95.0, 1e-9);  // channel.md §2
  EXPECT_NEAR(thermal_noise_dbm(1.8e6, 9.0), -102.447, 0.001);
  // Signal -80 dBm, one interferer -83 dBm, noise -95: S/(N+I) = -80 - 10log10(10^-8.3 + 10^-9.5).
  const double expect = -80.0 - 10.0 * std::log10(std::pow(10.0, -8.3) + std::pow(10.0, -9.5));
  EXPECT_NEAR(sinr_db(-80.0, dbm_to_mw(-83.0), -95.0), expect, 1e-9);
  EXPECT_NEAR(sinr_db(-80.0, 0.0, -95.0), 15.0, 1e-9);
}

TEST(Phy, Ieee80211pDurationsMatchTheFormula) {
  const int ndbps[] = {24, 36, 48, 72, 96, 144, 192, 216};
  for (int mcs = 0; mcs <= 7; ++mcs) {
    auto m = ieee80211p_mode(mcs);
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(m->data_bits_per_symbol, ndbps[mcs]);
    for (int bytes : {1, 100, 190, 300, 1500}) {
      const long symbols = static_cast<long>(std::ceil((8.0 * bytes + 22.0) / ndbps[mcs]));
      EXPECT_EQ(ieee80211p_duration(bytes, *m), Time::from_us(40 + 8 * symbols)) << "MCS " << mcs << " " << bytes << " B";
    }
  }
  // Spot values by hand: 190 B at MCS 2 -> ceil(1542/48) = 33 symbols -> 304 us; 300 B at MCS 0 -> 101 -> 848 us.
  EXPECT_EQ(ieee80211p_duration(190, *ieee80211p_mode(2)), Time::from_us(304));
  EXPECT_EQ(ieee80211p_duration(300, *ieee80211p_mode(0)), Time::from_us(848));
  EXPECT_FALSE(ieee80211p_mode(-1).ok());
  EXPECT_FALSE(ieee80211p_mode(8).ok());
  Ieee80211pTiming t;
  EXPECT_EQ(t.aifs(), Time::from_us(32 + 6 * 13));
}

TEST(Per, GoubetTableOverEbN0) {
  // 6 Mb/s in 10 MHz: Eb/N0 = SINR + 10 log10(10/6) = SINR + 2.218 dB.
  const PerModel m = *PerModel::goubet_80211p(6e6, 10e6);
  EXPECT_EQ(m.kind(), PerKind::kTable);
  const double off = 10.0 * std::log10(10.0 / 6.0);
  EXPECT_DOUBLE_EQ(m.per(-20.0), 1.0);
  EXPECT_DOUBLE_EQ(m.per(5.0 - off), 1.0);
  EXPECT_NEAR(m.per(10.0 - off), 0.4, 1e-12);
  EXPECT_NEAR(m.per(7.5 - off), 0.7, 1e-12);      // halfway between 1 and 0.4
  EXPECT_NEAR(m.per(15.0 - off), 1.5e-2, 1e-12);
  EXPECT_NEAR(m.per(35.0 - off), 1e-3, 1e-12);
  EXPECT_DOUBLE_EQ(m.per(60.0), 1e-3);            // flat beyond the last point
  for (double s = -5.0; s < 40.0; s += 0.25) EXPECT_LE(m.per(s + 0.25), m.per(s));
  // 18 Mb/s: the same curve shifted by 10 log10(10/18) = -2.55 dB in SINR.
  EXPECT_NEAR(PerModel::goubet_80211p(18e6, 10e6)->per(10.0 - 10.0 * std::log10(10.0 / 18.0)), 0.4, 1e-12);
  EXPECT_FALSE(PerModel::goubet_80211p(0.0, 10e6).ok());
}

TEST(Phy, LteTransportBlocks) {
  EXPECT_EQ(*lte_itbs(7), 7);
  EXPECT_EQ(*lte_itbs(11), 10);
  EXPECT_EQ(*lte_itbs(21), 19);
  EXPECT_FALSE(lte_itbs(29).ok());
  EXPECT_FALSE(lte_itbs(-1).ok());
  EXPECT_EQ(*lte_tbs_bits(7, 12), 1480);
  EXPECT_EQ(*lte_tbs_bits(9, 48), 7480);
  EXPECT_EQ(*lte_tbs_bits(7, 16), 1976);  // 1480 + 992 * 4/8 = 1976, a whole byte
  EXPECT_FALSE(lte_tbs_bits(8, 20).ok());
  LteSidelinkConfig c;  // 10 MHz, 5 x 10 PRB, MCS 7
  EXPECT_EQ(c.n_prb(), 50);
  EXPECT_EQ(c.n_subchannels(), 5);
  // 190 B = 1520 bits: 1 subchannel (8 PSSCH PRB) carries 976 bits, 2 subchannels (18 PRB) 2224.
  EXPECT_EQ(*lte_subchannels_needed(190, c), 2);
  c.mcs = 9;
  // Full band at MCS 9 (48 PSSCH PRB): 7480 bits / ms ~ AutoCast's 7.2 Mb/s.
  EXPECT_NEAR(*lte_rate_bps(c, 5), 7.48e6, 1.0);
  c.bandwidth_mhz = 0.0;
  EXPECT_FALSE(validate(c).ok());
  EXPECT_FALSE(lte_subchannels_needed(190, c).ok());
  c.bandwidth_mhz = 10.0;
  c.mcs = 40;
  EXPECT_FALSE(validate(c).ok());
}

}  // namespace
}  // namespace autocast::radio
