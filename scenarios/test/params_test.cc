#include "scenarios/params.h"

#include <gtest/gtest.h>

namespace autocast::scenarios {
namespace {

struct BadSet {
  const char* assignment;
  const char* message_part;
};

class ParamsRejects : public ::testing::TestWithParam<BadSet> {};

TEST_P(ParamsRejects, WithAClearMessage) {
  Params p;
  auto st = p.apply_assignment(GetParam().assignment, "--set");
  ASSERT_FALSE(st.ok()) << GetParam().assignment;
  EXPECT_NE(st.error().message.find(GetParam().message_part), std::string::npos) << st.error().message;
}

INSTANTIATE_TEST_SUITE_P(Cases, ParamsRejects, ::testing::Values(
    BadSet{"warp_speed=9", "unknown parameter 'warp_speed'"},
    BadSet{"ego_speed_kmh=-5", "ego_speed_kmh = -5: expected a number > 0"},
    BadSet{"ego_speed_kmh=fast", "expected a number"},
    BadSet{"step_ms=0", "step_ms = 0: expected an integer > 0"},
    BadSet{"seed=1.5", "expected an integer"},
    BadSet{"mode=telepathy", "expected one of none, single, autocast, oracle"},
    BadSet{"background=maybe", "expected a boolean"},
    BadSet{"novalue", "expected key=value"}));

TEST(Params, AcceptsAndCanonicalises) {
  Params p;
  ASSERT_TRUE(p.apply_assignment("delta_s=-0.25", "--set").ok());
  ASSERT_TRUE(p.apply_assignment("mode=single", "--set").ok());
  EXPECT_DOUBLE_EQ(p.get_double("delta_s"), -0.25);
  EXPECT_EQ(p.get_string("mode"), "single");
  const std::string json = p.to_json();
  EXPECT_NE(json.find("\"delta_s\":-0.25"), std::string::npos) << json;
  Params q;
  ASSERT_TRUE(q.apply_assignment("mode=single", "--set").ok());
  ASSERT_TRUE(q.apply_assignment("delta_s=-0.25", "--set").ok());
  EXPECT_EQ(json, q.to_json());  // order of assignments does not matter
}

}  // namespace
}  // namespace autocast::scenarios
