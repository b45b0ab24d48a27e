#include "results/env_awareness.h"

#include <gtest/gtest.h>

namespace autocast::results {
namespace {

TEST(EnvironmentAwareness, SharesOfNearbyVehiclesKnownAveragedOverSamples) {
  EnvironmentAwareness a(100.0);
  EXPECT_FALSE(a.result());
  // Observer 0 at the origin; 1 and 2 within 100 m, 3 at 150 m does not count.
  const std::vector<PlacedVehicle> all = {{0, 0, 0}, {1, 50, 0}, {2, 0, 99}, {3, 150, 0}};
  a.observe(all[0], all, /*own=*/{1, 3}, /*received=*/{2});  // own 1/2, combined 2/2
  a.observe(all[1], all, /*own=*/{}, /*received=*/{});
  const auto r = a.result();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->samples, 2);
  // Vehicle 1 at (50, 0): 0 at 50 m, 2 at hypot(50, 99) = 110.9 m, 3 at 100 m (inclusive): 0 and 3, knows none.
  EXPECT_DOUBLE_EQ(r->own, (0.5 + 0.0) / 2);
  EXPECT_DOUBLE_EQ(r->combined, (1.0 + 0.0) / 2);
  EXPECT_DOUBLE_EQ(r->radius_m, 100.0);
}

TEST(EnvironmentAwareness, ALoneVehicleGivesNoSample) {
  EnvironmentAwareness a(10.0);
  const std::vector<PlacedVehicle> all = {{0, 0, 0}, {1, 50, 0}};
  a.observe(all[0], all, {1}, {1});
  EXPECT_FALSE(a.result());
}

}  // namespace
}  // namespace autocast::results
