// The build records its source: 12 hex digits of the commit, "-dirty" when tracked files differed,
// or "unknown" outside a git checkout.
#include "sim/core/build_info.h"

#include <gtest/gtest.h>

#include <regex>

namespace autocast {
namespace {

TEST(BuildInfo, BuildSourceHasTheDocumentedShape) {
  const std::string b = build_source();
  ASSERT_FALSE(b.empty());
  EXPECT_TRUE(std::regex_match(b, std::regex("[0-9a-f]{12}(-dirty)?|unknown"))) << b;
  EXPECT_EQ(build_source(), b);  // fixed for the life of the binary
}

}  // namespace
}  // namespace autocast
