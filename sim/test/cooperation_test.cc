// Background vehicles in the AutoCast planes: with the background stream on, background vehicles are
// scheduled as senders and deliver to the ego; the data-plane rate limits what gets through; the
// same configuration twice gives identical rows under every MAC.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sim/run.h"

namespace autocast::sim {
namespace {

std::vector<std::string> busy_left_turn(std::vector<std::string> extra) {
  // 4800 veh/h: 10-20 background vehicles in the RSU's domain while ego and collider meet.
  std::vector<std::string> sets = {"mode=autocast", "background=true", "background_veh_per_h=4800", "delta_s=0"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return sets;
}

RunOutput run(const std::vector<std::string>& sets) {
  auto sc = scenarios::load_scenario("left_turn", sets);
  EXPECT_TRUE(sc.ok()) << sc.error().message;
  auto out = run_scenario(*sc);
  EXPECT_TRUE(out.ok()) << out.error().message;
  return out.ok() ? std::move(*out) : RunOutput{};
}

bool is_background(const std::string& name) { return name.rfind("bg_", 0) == 0; }

int delivered(const RunOutput& out) {
  int n = 0;
  for (const auto& d : out.deliveries) n += d.delivered;
  return n;
}

TEST(Background, VehiclesAreScheduledAndDeliverToTheEgo) {
  const RunOutput out = run(busy_left_turn({}));
  int scheduled_background = 0, to_ego = 0;
  for (const auto& s : out.schedules) scheduled_background += is_background(s.sender);
  for (const auto& d : out.deliveries) to_ego += d.delivered && is_background(d.sender) && d.receiver == "ego";
  EXPECT_GT(scheduled_background, 0);
  EXPECT_GT(to_ego, 0);
  ASSERT_TRUE(out.result.reward_ratio && out.result.delivered_scheduled_ratio);
  EXPECT_LE(*out.result.reward_ratio, *out.result.delivered_scheduled_ratio + 1e-12);
}

TEST(Background, LowRateDeliversFewerObjects) {
  const RunOutput slow = run(busy_left_turn({"radio.rate_mbps=1"}));
  const RunOutput fast = run(busy_left_turn({"radio.rate_mbps=20"}));
  EXPECT_LT(delivered(slow), delivered(fast));
  EXPECT_LT(slow.schedules.size(), fast.schedules.size());
  ASSERT_TRUE(slow.result.reward_ratio && fast.result.reward_ratio);
  EXPECT_LT(*slow.result.reward_ratio, *fast.result.reward_ratio);
}

class SameRows : public ::testing::TestWithParam<std::string> {};

TEST_P(SameRows, SameSeedTwice) {
  const auto sets = busy_left_turn({"radio.mac=" + GetParam(), "timeout_s=6"});
  const RunOutput a = run(sets), b = run(sets);
  EXPECT_EQ(a.result, b.result);
  EXPECT_EQ(a.schedules, b.schedules);
  EXPECT_EQ(a.deliveries, b.deliveries);
  EXPECT_EQ(a.series, b.series);
  EXPECT_FALSE(a.deliveries.empty());
}

INSTANTIATE_TEST_SUITE_P(Macs, SameRows, ::testing::Values("tdma", "csma", "sps"));

}  // namespace
}  // namespace autocast::sim
