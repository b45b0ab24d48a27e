// The highway beaconing study: settings parse and reject bad input; a small run is deterministic and
// has the expected PRR shape for each MAC.
#include <gtest/gtest.h>

#include "radio_models/metrics.h"
#include "tools/studies/highway_study.h"

namespace autocast::radio {
namespace {

TEST(Study, SettingsParseAndReject) {
  HighwayStudyConfig c;
  EXPECT_TRUE(apply_setting(c, "tx_power_dbm=20").ok());
  EXPECT_DOUBLE_EQ(c.tx_power_dbm, 20.0);
  EXPECT_TRUE(apply_setting(c, "mac=csma").ok());
  EXPECT_EQ(c.mac, MacKind::kCsma);
  EXPECT_TRUE(apply_setting(c, "pathloss=tr36885-b1").ok());
  EXPECT_EQ(c.pathloss, PathLossModel::kTr36885B1);
  const char* bad[] = {"colour=red", "lanes=0", "lanes=two", "rate_hz=-1", "mac=aloha", "noequals",
                       "bandwidth_mhz=0", "pathloss=winner", "shadowing=maybe", "=3"};
  for (const char* b : bad) {
    auto st = apply_setting(c, b);
    EXPECT_FALSE(st.ok()) << b;
    if (!st.ok()) {
      EXPECT_FALSE(st.error().message.empty());
    }
  }
  auto unknown = apply_setting(c, "colour=red");
  EXPECT_NE(unknown.error().message.find("colour"), std::string::npos);
  EXPECT_EQ(study_parameters(c).size(), study_keys().size());
}

TEST(Study, McsOutOfRangeIsAnError) {
  HighwayStudyConfig c;
  c.mcs = 40;
  EXPECT_FALSE(run_highway_study(c).ok());
  c.mac = MacKind::kCsma;
  c.mcs = 9;
  EXPECT_FALSE(run_highway_study(c).ok());
}

HighwayStudyConfig small(MacKind mac) {
  HighwayStudyConfig c;
  c.length_m = 1000.0;
  c.density_veh_per_km = 40.0;
  c.duration_s = 1.5;
  c.warmup_s = 1.0;
  c.mac = mac;
  c.mcs = mac == MacKind::kCsma ? 2 : 7;
  c.max_distance_m = 500.0;
  c.bin_m = 50.0;
  return c;
}

class StudyShape : public ::testing::TestWithParam<MacKind> {};

TEST_P(StudyShape, DeterministicAndFallingWithDistance) {
  const HighwayStudyConfig c = small(GetParam());
  auto a = run_highway_study(c);
  ASSERT_TRUE(a.ok()) << a.error().message;
  auto b = run_highway_study(c);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(a->prr, b->prr);
  EXPECT_EQ(a->log, b->log);
  EXPECT_EQ(a->vehicles, 40);
  EXPECT_GT(a->packets, 150);  // 40 vehicles x 10 Hz x 0.5 s = 200
  ASSERT_EQ(a->prr.size(), 10u);
  EXPECT_GT(a->prr.front().prr(), 0.85);
  EXPECT_LT(a->prr.back().prr(), a->prr.front().prr());
  EXPECT_GE(a->channel_busy_ratio, 0.0);
  EXPECT_LE(a->channel_busy_ratio, 1.0);
}
INSTANTIATE_TEST_SUITE_P(Macs, StudyShape, ::testing::Values(MacKind::kSps, MacKind::kCsma, MacKind::kTdma));

TEST(Metrics, PrrBinsFollowTr36885) {
  PrrCurve c(20.0, 100.0);
  c.add(5.0, true);
  c.add(19.99, false);
  c.add(20.0, true);
  c.add(150.0, true);  // beyond the last bin: ignored
  ASSERT_EQ(c.bins().size(), 5u);
  EXPECT_EQ(c.bins()[0].intended, 2);
  EXPECT_EQ(c.bins()[0].received, 1);
  EXPECT_DOUBLE_EQ(c.bins()[0].prr(), 0.5);
  EXPECT_EQ(c.bins()[1].intended, 1);
  const auto l = summarize_latency({4.0, 1.0, 3.0, 2.0, 10.0});
  EXPECT_EQ(l.count, 5);
  EXPECT_DOUBLE_EQ(l.mean_ms, 4.0);
  EXPECT_DOUBLE_EQ(l.p50_ms, 3.0);
  EXPECT_DOUBLE_EQ(l.max_ms, 10.0);
}

}  // namespace
}  // namespace autocast::radio
