#include "sim/core/status.h"

#include <gtest/gtest.h>

namespace autocast {
namespace {

Expected<int> parse_positive(int v) {
  if (v <= 0) return Error{"value " + std::to_string(v) + ": expected > 0"};
  return v;
}

TEST(Expected, ValueAndError) {
  auto good = parse_positive(3);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 3);
  auto bad = parse_positive(-1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "value -1: expected > 0");
}

TEST(ExpectedDeathTest, ValueOfErrorAborts) {
  auto bad = parse_positive(0);
  EXPECT_DEATH((void)bad.value(), "expected > 0");
}

Expected<int> doubled(int v) {
  AC_ASSIGN_OR_RETURN(const int x, parse_positive(v));
  return 2 * x;
}

Status check_both(int a, int b) {
  AC_TRY(parse_positive(a));
  AC_TRY(doubled(b));
  return ok_status();
}

TEST(Expected, PropagationMacrosReturnTheFirstError) {
  EXPECT_EQ(*doubled(4), 8);
  EXPECT_EQ(doubled(-2).error().message, "value -2: expected > 0");
  EXPECT_TRUE(check_both(1, 1).ok());
  EXPECT_EQ(check_both(-1, -2).error().message, "value -1: expected > 0");
  EXPECT_EQ(check_both(1, -2).error().message, "value -2: expected > 0");
}

}  // namespace
}  // namespace autocast
