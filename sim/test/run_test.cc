// Calibration of the three NHTSA worlds in mode=none (actors never react), and determinism.
// Each run starts its own SUMO; runs are sequential (one simulation per process).
#include "sim/run.h"

#include <gtest/gtest.h>

namespace autocast::sim {
namespace {

results::RunResult run(const std::string& scenario, std::vector<std::string> sets) {
  auto sc = scenarios::load_scenario(scenario, sets);
  EXPECT_TRUE(sc.ok()) << sc.error().message;
  auto out = run_scenario(*sc);
  EXPECT_TRUE(out.ok()) << out.error().message;
  return out.ok() ? out->result : results::RunResult{};
}

std::string kmh(double v) { return "collider_speed_kmh=" + std::to_string(v); }

class Calibration : public ::testing::TestWithParam<std::tuple<std::string, double>> {};

TEST_P(Calibration, DeltaZeroCrashes) {
  const auto& [scenario, speed] = GetParam();
  const auto r = run(scenario, {kmh(speed), "delta_s=0"});
  EXPECT_EQ(r.outcome, results::Outcome::kCrash) << scenario << " at " << speed << " km/h, closest " << r.closest_distance_m;
}

INSTANTIATE_TEST_SUITE_P(AllScenarios, Calibration,
                         ::testing::Combine(::testing::Values("overtaking", "left_turn", "red_light"),
                                            ::testing::Values(20.0, 30.0, 40.0)));

TEST(Calibration, IntersectionScenariosClearAtPlusMinusTwoSeconds) {
  for (const char* scenario : {"left_turn", "red_light"}) {
    for (const char* delta : {"delta_s=-2", "delta_s=2"}) {
      const auto r = run(scenario, {kmh(40), delta});
      EXPECT_NE(r.outcome, results::Outcome::kCrash) << scenario << " " << delta;
      EXPECT_GT(r.closest_distance_m, 0.0) << scenario << " " << delta;
    }
  }
}

TEST(Calibration, OvertakingClearsAtTheNegativeEnd) {
  // The collider passes the point where the ego would enter its lane before the ego gets there.
  for (double speed : {20.0, 30.0, 40.0}) {
    const auto r = run("overtaking", {kmh(speed), "delta_s=-2"});
    EXPECT_GT(r.closest_distance_m, 0.0) << speed;
  }
}

TEST(Determinism, SameConfigSameRows) {
  auto sc = scenarios::load_scenario("red_light", {"background=true", "delta_s=1"});
  ASSERT_TRUE(sc.ok());
  auto a = run_scenario(*sc);
  auto b = run_scenario(*sc);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->record.run_id, b->record.run_id);
  EXPECT_EQ(a->result, b->result);
  EXPECT_EQ(a->series, b->series);
  EXPECT_FALSE(a->series.empty());
}

}  // namespace
}  // namespace autocast::sim
