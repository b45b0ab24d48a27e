#include "sim/path.h"

#include <gtest/gtest.h>

namespace autocast::sim {
namespace {

TEST(Path, ArcLengthAndInterpolation) {
  Path p({{0, 0}, {10, 0}, {10, 10}});
  EXPECT_DOUBLE_EQ(p.length_m(), 20.0);
  EXPECT_TRUE(p.point_at(15).isApprox(Eigen::Vector2d(10, 5)));
  EXPECT_NEAR(p.heading_at(15), kPi / 2, 1e-12);
  EXPECT_NEAR(p.project({3, 1}), 3.0, 1e-12);
}

TEST(Path, FirstCrossing) {
  Path a({{0, -10}, {0, 10}});
  Path b({{-10, 2}, {10, 2}});
  double sa = 0, sb = 0;
  ASSERT_TRUE(a.first_crossing(b, sa, sb));
  EXPECT_NEAR(sa, 12.0, 1e-12);
  EXPECT_NEAR(sb, 10.0, 1e-12);
  Path c({{5, -10}, {5, 10}});
  EXPECT_FALSE(a.first_crossing(c, sa, sb));  // parallel
}

TEST(Path, PassManoeuvreShiftsLeftAndBack) {
  Path base({{0, 0}, {100, 0}});
  PassManoeuvre m{20, 80, 10, 3.5};
  EXPECT_DOUBLE_EQ(m.offset_at(10), 0.0);
  EXPECT_NEAR(m.offset_at(25), 1.75, 1e-12);  // half way up the cosine ramp
  EXPECT_DOUBLE_EQ(m.offset_at(50), 3.5);
  const Path shifted = shifted_path(base, m);
  EXPECT_NEAR(shifted.point_at(shifted.project({50, 3.5})).y(), 3.5, 1e-9);
  EXPECT_NEAR(shifted.point_at(shifted.length_m()).y(), 0.0, 1e-9);
}

TEST(Path, LaneChainFollowsJunctionLanes) {
  RoadNetwork net;
  Lane in{"a_0", "a", 0, {{0, -20, 0}, {0, -5, 0}}, 3.2, 10, false, true, {{"b_0", ":j_0_0"}}};
  Lane via{":j_0_0", ":j_0", 0, {{0, -5, 0}, {5, 0, 0}}, 3.2, 10, true, true, {{"b_0", ""}}};
  Lane out{"b_0", "b", 0, {{5, 0, 0}, {25, 0, 0}}, 3.2, 10, false, true, {}};
  net.lanes = {in, via, out};
  auto p = lane_chain_path(net, {"a_0", "b_0"});
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_NEAR(p->length_m(), 15 + std::sqrt(50.0) + 20, 1e-9);
  auto bad = lane_chain_path(net, {"b_0", "a_0"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("no connection"), std::string::npos);
}

}  // namespace
}  // namespace autocast::sim
