// Mode cpm on the built-in scenarios (with SUMO): the red-light runner reaches the ego as an object of
// other vehicles' CPMs, the run carries its CPM figures, and a scenario run with radio.mac = csma
// decodes with the validated 802.11p receiver unless radio.per_model says otherwise.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "radio_models/data_plane_mac.h"
#include "sim/run.h"

namespace autocast::sim {
namespace {

RunOutput run(const std::string& scenario, const std::vector<std::string>& sets) {
  auto sc = scenarios::load_scenario(scenario, sets);
  EXPECT_TRUE(sc.ok()) << sc.error().message;
  if (!sc.ok()) return {};
  auto out = run_scenario(*sc);
  EXPECT_TRUE(out.ok()) << out.error().message;
  return out.ok() ? std::move(*out) : RunOutput{};
}

TEST(CpmMode, RedLightRunnerReachesTheEgoAsAnObject) {
  const RunOutput out = run("red_light", {"mode=cpm"});
  ASSERT_TRUE(out.result.cpm.has_value());
  const results::CpmFigures& f = *out.result.cpm;
  EXPECT_GT(f.messages, 0);
  EXPECT_GT(f.objects, 0);
  EXPECT_GE(f.segments, f.messages);
  EXPECT_GT(f.bytes, 0);
  EXPECT_GT(f.vehicle_seconds, 0.0);
  std::int64_t in_histogram = 0;
  for (auto n : f.objects_histogram) in_histogram += n;
  EXPECT_EQ(in_histogram, f.messages);
  // The ego fused a received object that is the collider.
  ASSERT_TRUE(out.result.aware_shared_s.has_value());
  // ... and the rows show CPM objects delivered to it (object-level: 26 B each, no point cloud).
  int to_ego = 0;
  for (const auto& d : out.deliveries)
    if (d.delivered && d.receiver == "ego") {
      ++to_ego;
      EXPECT_EQ(d.bytes, 26);
    }
  EXPECT_GT(to_ego, 0);
  EXPECT_TRUE(out.schedules.empty());  // no AutoCast schedule ran
  ASSERT_TRUE(out.result.collective_perception.has_value());
  EXPECT_GT(out.result.collective_perception->aoi_samples, 0);
  // The objects put on air are the CPMs' objects, not their segments.
  EXPECT_EQ(out.result.collective_perception->objects_sent, f.objects);
}

TEST(CpmMode, SameSeedSameRows) {
  const RunOutput a = run("red_light", {"mode=cpm", "timeout_s=6"}), b = run("red_light", {"mode=cpm", "timeout_s=6"});
  EXPECT_EQ(a.result, b.result);
  EXPECT_EQ(a.deliveries, b.deliveries);
}

// radio.per_model = auto: csma decodes with Goubet et al.'s FER table (the receiver validated against
// Sepulcre et al. 2021), so the run equals one with radio.per_model = goubet and differs from the
// LTE-V2X MCS curve every MAC used before. A low transmit power puts the links where the curves differ.
TEST(ScenarioPhy, CsmaUsesTheValidated80211pReceiverByDefault) {
  const std::vector<std::string> base{"mode=autocast", "radio.mac=csma", "radio.tx_power_dbm=-10", "timeout_s=8"};
  const auto with = [&](const char* per) {
    auto sets = base;
    if (per) sets.push_back(std::string("radio.per_model=") + per);
    return run("left_turn", sets);
  };
  const RunOutput by_default = with(nullptr), goubet = with("goubet"), mcs_curve = with("logistic");
  ASSERT_FALSE(by_default.deliveries.empty());
  EXPECT_EQ(by_default.deliveries, goubet.deliveries);
  EXPECT_EQ(by_default.result.fingerprint, goubet.result.fingerprint);
  EXPECT_NE(by_default.deliveries, mcs_curve.deliveries);
}

TEST(ScenarioPhy, AutoFollowsTheMac) {
  const auto kind = [](const char* per, const char* mac) {
    auto m = radio::data_plane_per(per, mac, 7, 7.2e6, 10e6);
    EXPECT_TRUE(m.ok());
    return m.ok() ? m->kind() : radio::PerKind::kThreshold;
  };
  EXPECT_EQ(kind("auto", "csma"), radio::PerKind::kTable);
  EXPECT_EQ(kind("auto", "tdma"), radio::PerKind::kLogistic);
  EXPECT_EQ(kind("auto", "sps"), radio::PerKind::kLogistic);
  EXPECT_EQ(kind("logistic", "csma"), radio::PerKind::kLogistic);
  EXPECT_EQ(kind("goubet", "tdma"), radio::PerKind::kTable);
  EXPECT_FALSE(radio::data_plane_per("auto", "tdma", 3, 7.2e6, 10e6).ok());  // no MCS 3 curve
}

}  // namespace
}  // namespace autocast::sim
