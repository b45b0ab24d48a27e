// --set ego on a user's SUMO configuration (issue 14): the named SUMO vehicle is driven by the AutoCast
// planner from its departure on, always equipped, and judged against every other vehicle; an ego that
// is not in the routes, departs after the timeout, or a mode that senses nothing is refused.
// The scenario is sim/test/data/junction: a signalised four-arm junction (arms 150 m, one lane each,
// 13.89 m/s), flows from every arm; flow "ns" (600 veh/h, N to S) has its vehicle ns.1 at t = 6 s (behind ns.0), on green.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "results/metrics.h"
#include "scenarios/scenario.h"
#include "sim/run.h"

namespace autocast::sim {
namespace {

const std::string kCfg = std::string(AUTOCAST_SOURCE_DIR) + "/sim/test/data/junction/junction.sumocfg";

scenarios::Scenario scenario(std::vector<std::string> extra) {
  std::vector<std::string> sets = {"mode=autocast", "penetration=1.0", "seed=1", "timeout_s=50", "lidar.model=VLP-16"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  auto sc = scenarios::sumocfg_scenario(kCfg, sets);
  EXPECT_TRUE(sc) << sc.error().message;
  return *sc;
}

std::map<long long, std::pair<double, double>> track_of(const RunOutput& out, const std::string& name) {
  std::map<long long, std::pair<double, double>> t;
  for (const auto& r : out.series)
    if (r.actor == name) t[std::llround(r.t_s * 1000)] = {r.x_m, r.y_m};
  return t;
}

TEST(SumoEgo, PlannerDrivesItToItsRouteEndAndItIsJudgedAgainstEveryone) {
  // equipped_types=truck: the ego (a car) is equipped all the same.
  const auto sc = scenario({"ego=ns.1", "equipped_types=truck"});
  auto out = run_scenario(sc);
  ASSERT_TRUE(out) << out.error().message;
  EXPECT_TRUE(std::binary_search(out->equipped.begin(), out->equipped.end(), "ns.1"));
  for (const auto& v : out->equipped) EXPECT_TRUE(v == "ns.1" || v.rfind("se.", 0) == 0) << v;
  EXPECT_EQ(out->result.outcome, results::Outcome::kSafe);
  EXPECT_TRUE(std::isfinite(out->result.closest_distance_m));
  EXPECT_GT(out->result.closest_distance_m, 0.0);
  EXPECT_FALSE(out->result.reaction_time_s);  // no collider: nothing made up
  EXPECT_FALSE(out->result.aware_own_s);
  EXPECT_FALSE(out->result.aware_shared_s);
  // It reached its route's end, the south end of lane CS_0 (the net's offset puts node S at (150, 0)),
  // and the run stopped there, before the timeout.
  const auto ego = track_of(*out, "ns.1");
  ASSERT_FALSE(ego.empty());
  EXPECT_NEAR(ego.rbegin()->second.first, 148.4, 0.5);
  EXPECT_LT(ego.rbegin()->second.second, 8.0);
  EXPECT_LT(out->record.sim_s, 50.0);

  // The same run without ego: SUMO drives ns.1 (its own car following, speed factor): elsewhere.
  auto plain = run_scenario(scenario({"equipped_types=truck"}));
  ASSERT_TRUE(plain) << plain.error().message;
  EXPECT_FALSE(std::binary_search(plain->equipped.begin(), plain->equipped.end(), "ns.1"));
  const auto sumo = track_of(*plain, "ns.1");
  double apart = 0.0;
  for (const auto& [t, p] : ego)
    if (const auto it = sumo.find(t); it != sumo.end())
      apart = std::max(apart, std::hypot(p.first - it->second.first, p.second - it->second.second));
  std::printf("deliveries %zu, wall %.2f s\n", out->deliveries.size(), out->record.wall_s);
  std::printf("ns.1: %s, closest %.2f m, min TTC %.2f s, PET %.2f s, sim %.1f s, %zu equipped; at most %.1f m from SUMO's ns.1\n",
              results::outcome_name(out->result.outcome), out->result.closest_distance_m, out->result.min_ttc_s, out->result.pet_s, out->record.sim_s,
              out->equipped.size(), apart);
  EXPECT_GT(apart, 1.0);

  // Deterministic: the same seed gives the same rows.
  auto again = run_scenario(sc);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again->series, out->series);
  EXPECT_EQ(again->result, out->result);
  EXPECT_EQ(again->equipped, out->equipped);
}

// The ego against everyone (results::MetricsParams::ego_vs_all): a leader it follows at 0.54 s
// through the same cells is no PET conflict (SSAM: under 30 degrees a conflict is rear-end, judged by
// TTC), a vehicle crossing its path 0.17 s after it is.
results::RunResult ego_against(const VehicleState& other_at_0, Eigen::Vector2d other_velocity, double crossing_deg) {
  results::MetricsParams mp;
  mp.ego_vs_all = true;
  mp.ego_crossing_deg = crossing_deg;
  results::Metrics m(mp);
  for (int k = 1; k <= 60; ++k) {
    const double t = 0.1 * k;
    WorldSnapshot w;
    w.time = Time::from_seconds(t);
    VehicleState ego;
    ego.id = VehicleId{0};
    ego.name = "ego";
    ego.role = Role::kEgo;
    ego.pose = {10.0 * t - 20.0, 0.0, 0.0};  // east at 10 m/s
    ego.speed_mps = 10.0;
    VehicleState o = other_at_0;
    o.pose.x_m += other_velocity.x() * t;
    o.pose.y_m += other_velocity.y() * t;
    w.vehicles = {ego, o};
    m.observe(w);
  }
  return m.result(/*ego_cleared=*/true);
}

TEST(SumoEgo, MetricsJudgeCrossingNotFollowingByPet) {
  VehicleState leader;
  leader.id = VehicleId{1};
  leader.name = "leader";
  leader.pose = {-10.0, 0.0, 0.0};  // 10 m ahead (5.5 m gap), same speed
  leader.speed_mps = 10.0;
  const auto follow = ego_against(leader, {10.0, 0.0}, 30.0);
  EXPECT_NEAR(follow.closest_distance_m, 5.5, 1e-6);
  EXPECT_FALSE(std::isfinite(follow.pet_s));
  EXPECT_EQ(follow.outcome, results::Outcome::kSafe);
  // Every shared cell (the scenarios' rule): the follower's 0.55 s would be a near miss.
  const auto every_cell = ego_against(leader, {10.0, 0.0}, 0.0);
  EXPECT_LT(every_cell.pet_s, 0.7);
  EXPECT_EQ(every_cell.outcome, results::Outcome::kNearMiss);

  VehicleState crossing;  // northbound, its front reaches the ego's path 0.17 s after the ego's rear left it
  crossing.id = VehicleId{1};
  crossing.name = "crossing";
  crossing.pose = {10.0, -38.0, kPi / 2};
  crossing.speed_mps = 10.0;
  const auto cross = ego_against(crossing, {0.0, 10.0}, 30.0);
  EXPECT_LT(cross.pet_s, 1.5);
  EXPECT_EQ(cross.outcome, results::Outcome::kNearMiss);
}

struct Refused {
  std::vector<std::string> sets;
  std::string message_part;
};

class SumoEgoRefused : public ::testing::TestWithParam<Refused> {};

TEST_P(SumoEgoRefused, BeforeAnythingRuns) {
  const auto sc = scenario(GetParam().sets);
  bool bad_input = false;
  auto out = run_scenario(sc, &bad_input);
  ASSERT_FALSE(out);
  EXPECT_TRUE(bad_input);
  EXPECT_NE(out.error().message.find(GetParam().message_part), std::string::npos) << out.error().message;
  EXPECT_NE(out.error().message.find("junction.sumocfg"), std::string::npos) << out.error().message;
  EXPECT_EQ(out.error().message.find('\n'), std::string::npos);
  EXPECT_FALSE(check_sumocfg_ego(sc));
}

INSTANTIATE_TEST_SUITE_P(Cases, SumoEgoRefused, ::testing::Values(
    Refused{{"ego=nobody"}, "ego = nobody"},
    Refused{{"ego=nobody"}, "no vehicle, trip or flow"},
    Refused{{"ego=nobody"}, "they define e.g. "},                  // ids the user can pick instead
    Refused{{"ego=ns.100"}, "raise --set timeout_s above 600"},    // what to change
    Refused{{"ego=ns.100"}, "departs at 600"},  // begin 0 + 100 x 3600/600 s, after timeout_s = 50
    Refused{{"ego=ns.0", "mode=none"}, "mode none senses and plans nothing"}));

TEST(SumoEgo, RefusedOnABuiltInScenario) {
  auto sc = scenarios::load_scenario("left_turn", {"mode=autocast", "ego=ns.0"});
  ASSERT_TRUE(sc) << sc.error().message;
  const Status st = check_sumocfg_ego(*sc);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("only for --sumocfg"), std::string::npos) << st.error().message;
  EXPECT_FALSE(run_scenario(*sc));
}

}  // namespace
}  // namespace autocast::sim
