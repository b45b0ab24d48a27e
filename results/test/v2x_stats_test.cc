#include "results/v2x_stats.h"

#include <gtest/gtest.h>

namespace autocast::results {
namespace {

TEST(V2xStats, RatiosOfWhatWasKnownScheduledAndDelivered) {
  V2xStats s;
  s.requested_reward = 10;
  s.scheduled_reward = 8;
  s.delivered_reward = 6;
  s.intended = 8;
  s.delivered = 6;
  s.latency_ms_sum = 120;
  s.fused = 4;
  s.staleness_ms_sum = 200;
  RunResult r;
  s.fill(r, true);
  EXPECT_DOUBLE_EQ(*r.reward_ratio, 0.6);
  EXPECT_DOUBLE_EQ(*r.delivered_scheduled_ratio, 0.75);
  EXPECT_DOUBLE_EQ(*r.object_loss_rate, 0.25);
  EXPECT_DOUBLE_EQ(*r.scheduled_latency_ms, 20.0);
  EXPECT_DOUBLE_EQ(*r.staleness_ms, 50.0);
}

TEST(V2xStats, WithoutSharingOnlyStalenessAndNothingFromZeros) {
  V2xStats s;
  s.requested_reward = 10;
  RunResult r;
  s.fill(r, false);
  EXPECT_FALSE(r.reward_ratio);
  EXPECT_FALSE(r.staleness_ms);
  s.fill(r, true);
  EXPECT_DOUBLE_EQ(*r.reward_ratio, 0.0);
  EXPECT_FALSE(r.delivered_scheduled_ratio);
  EXPECT_FALSE(r.scheduled_latency_ms);
}

}  // namespace
}  // namespace autocast::results
