#include "results/awareness.h"

#include <gtest/gtest.h>

namespace autocast::results {
namespace {

TEST(Awareness, ReactionTimeIsLastBrakeMinusFirstAwareness) {
  Awareness a;
  a.set_last_brake_time(Time::from_seconds(6.5));
  a.observe(Time::from_seconds(0.1), false, false);
  EXPECT_FALSE(a.reaction_time_s());
  a.observe(Time::from_seconds(1.2), false, true);
  a.observe(Time::from_seconds(3.0), true, true);
  ASSERT_TRUE(a.reaction_time_s());
  EXPECT_DOUBLE_EQ(*a.reaction_time_s(), 5.3);
  RunResult r;
  a.fill(r);
  EXPECT_DOUBLE_EQ(*r.aware_shared_s, 1.2);
  EXPECT_DOUBLE_EQ(*r.aware_own_s, 3.0);
  EXPECT_EQ(*r.awareness_source, AwarenessSource::kShared);
}

TEST(Awareness, TooLateClampsAtZeroAndOwnWinsTies) {
  Awareness a;
  a.set_last_brake_time(Time::from_seconds(2.0));
  a.observe(Time::from_seconds(2.5), true, true);
  EXPECT_DOUBLE_EQ(*a.reaction_time_s(), 0.0);
  RunResult r;
  a.fill(r);
  EXPECT_EQ(*r.awareness_source, AwarenessSource::kOwn);
}

TEST(Awareness, NeverAwareLeavesTheResultEmpty) {
  Awareness a;
  a.set_last_brake_time(Time::from_seconds(2.0));
  RunResult r;
  a.fill(r);
  EXPECT_FALSE(r.reaction_time_s);
  EXPECT_FALSE(r.awareness_source);
}

}  // namespace
}  // namespace autocast::results
