// Calibration of the three NHTSA worlds in mode=none (actors never react), and determinism.
// Each run starts its own SUMO; runs are sequential (one simulation per process).
#include "sim/run.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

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
      if (std::string(scenario) == "left_turn" && std::string(delta) == "delta_s=-2") continue;  // the stream: below
      const auto r = run(scenario, {kmh(40), delta});
      EXPECT_NE(r.outcome, results::Outcome::kCrash) << scenario << " " << delta;
      EXPECT_GT(r.closest_distance_m, 0.0) << scenario << " " << delta;
    }
  }
}

// Left turn at delta -2 s, 40 km/h: the collider crosses 2 s ahead of the unreacting ego, but the
// stream's second car, which enters at the collider's start 1.8 s after it (20 m at 40 km/h), comes
// 0.2 s before the ego: that one hits it, the collider does not.
TEST(Calibration, LeftTurnStreamMeetsAnEgoTheColliderMissed) {
  auto sc = scenarios::load_scenario("left_turn", {kmh(40), "delta_s=-2"});
  ASSERT_TRUE(sc.ok()) << sc.error().message;
  auto out = run_scenario(*sc);
  ASSERT_TRUE(out.ok()) << out.error().message;
  ASSERT_FALSE(out->contacts.empty());
  for (const auto& c : out->contacts) {
    EXPECT_TRUE(c.a == "ego" || c.b == "ego") << c.a << " " << c.b;
    EXPECT_NE(c.a == "ego" ? c.b : c.a, "collider");
  }
  EXPECT_EQ(out->contacts.front().a == "ego" ? out->contacts.front().b : out->contacts.front().a, "collider_2");
}

// mode none scripts every actor: the runner's sync (modes that drive actors only) changes nothing.
TEST(Calibration, ModeNoneRunnerIsOnSchedule) {
  const auto a = run("red_light", {kmh(30), "delta_s=0"});
  const auto b = run("red_light", {kmh(30), "delta_s=0", "sync.gain=0.5", "sync.hold_m=60"});
  EXPECT_EQ(a.outcome, results::Outcome::kCrash);
  EXPECT_EQ(a, b);
}

// (Overtaking has no clear end in mode none any more: the unreacting ego spends ~4 s in the oncoming
// lane, longer than delta's +-2 s, and the stream follows the collider.)

TEST(Plan, OvertakingEgoStartsBehindTheTruckFacingAStream) {
  auto sc = scenarios::load_scenario("overtaking", {kmh(30), "delta_s=1"});
  ASSERT_TRUE(sc.ok()) << sc.error().message;
  auto run = ScenarioRun::start(*sc);
  ASSERT_TRUE(run.ok()) << run.error().message;
  const ScenarioPlan& plan = (*run)->plan();
  const ActorPlan* ego = plan.find("ego");
  const ActorPlan* truck = plan.find("occluder");
  const ActorPlan* c1 = plan.find("collider");
  ASSERT_TRUE(ego && truck && c1);
  // Ego front 88 m (gap_m) behind the truck's rear: centres 88 + (10 + 4.6) / 2 apart along the road
  // (the truck stands 0.8 m toward the oncoming lane, lateral_m).
  const Eigen::Vector2d apart = truck->path.point_at(truck->start_s_m) - ego->path.point_at(ego->start_s_m);
  EXPECT_NEAR(std::abs(apart.x()), 88.0 + 7.3, 0.05);
  EXPECT_NEAR(std::abs(apart.y()), 0.8, 0.05);
  // Conflict point abeam the truck's centre; the unreacting ego gets there at its speed.
  EXPECT_NEAR(plan.conflict_point.x(), truck->path.point_at(truck->start_s_m).x(), 0.05);
  EXPECT_NEAR(plan.ego_conflict_time_s, (ego->conflict_s_m - ego->start_s_m) / ego->speed_mps, 1e-9);
  EXPECT_NEAR(plan.collider_conflict_time_s, plan.ego_conflict_time_s + 1.0, 1e-9);
  EXPECT_NEAR(c1->start_s_m, c1->conflict_s_m - c1->speed_mps * plan.collider_conflict_time_s, 1e-9);
  // The body enters the oncoming lane (the collider's strip) on the pull-out, before the conflict point.
  EXPECT_GT(plan.ego_entry_time_s, 0.5);
  EXPECT_LT(plan.ego_entry_time_s, plan.ego_conflict_time_s - 1.0);
  // The stream: one car length + 40 m behind each other, same speed, no conflict point of their own.
  for (int k = 2; k <= 3; ++k) {
    const ActorPlan* f = plan.find("collider_" + std::to_string(k));
    ASSERT_TRUE(f) << k;
    EXPECT_NEAR(f->start_s_m, c1->start_s_m - (k - 1) * 44.6, 1e-9) << k;
    EXPECT_EQ(f->speed_mps, c1->speed_mps);
    EXPECT_LT(f->conflict_s_m, 0.0);
    EXPECT_EQ(f->role, Role::kCollider);
  }
}

// Crossing at right angles: the ego's front corners reach the collider's strip when its centre is
// half its length plus half the collider's width before the crossing point (to the 0.1 m scan step).
TEST(Plan, RedLightEntryIsHalfALengthAndHalfAWidthBeforeTheCrossing) {
  auto sc = scenarios::load_scenario("red_light", {kmh(30)});
  ASSERT_TRUE(sc.ok()) << sc.error().message;
  auto run = ScenarioRun::start(*sc);
  ASSERT_TRUE(run.ok()) << run.error().message;
  const ScenarioPlan& plan = (*run)->plan();
  const double v = plan.find("ego")->speed_mps;
  EXPECT_NEAR((plan.ego_conflict_time_s - plan.ego_entry_time_s) * v, 4.6 / 2 + 1.9 / 2, 0.15);
}

// Left turn (issue 30): the collider leads a stream from a source at its start, as the reference's:
// all 7 followers at every speed (before, the 190 m approach held only 1-3 at 40 km/h), each entering
// there 20 m (centre to centre) after the one before: every 1.8 s at 40 km/h. The opposite truck
// stands in its lane just inside the junction, its rear bumper 3 m past the stop line, turned 30
// degrees to the left about its rear.
TEST(Plan, LeftTurnStreamFromASourceAndTurnedTruck) {
  auto sc = scenarios::load_scenario("left_turn", {kmh(40), "delta_s=1"});
  ASSERT_TRUE(sc.ok()) << sc.error().message;
  auto run = ScenarioRun::start(*sc);
  ASSERT_TRUE(run.ok()) << run.error().message;
  const ScenarioPlan& plan = (*run)->plan();
  const ActorPlan* c1 = plan.find("collider");
  ASSERT_TRUE(c1);
  EXPECT_EQ(c1->enter, Time{});
  for (int k = 2; k <= 8; ++k) {
    const ActorPlan* f = plan.find("collider_" + std::to_string(k));
    ASSERT_TRUE(f) << k;
    EXPECT_EQ(f->start_s_m, c1->start_s_m) << k;
    EXPECT_EQ(f->enter, Time::from_ms(1800 * (k - 1))) << k;  // 20 m / (40 / 3.6 m/s)
    EXPECT_EQ(f->speed_mps, c1->speed_mps);
    EXPECT_FALSE(f->avoid);
    EXPECT_FALSE(f->sync_ego);
    EXPECT_LT(f->conflict_s_m, 0.0);
  }
  EXPECT_FALSE(plan.find("collider_9"));
  // The truck: N_in_1 (southbound, heading -90 degrees) ends at the stop line y = 11 at x = -1.75;
  // its rear bumper 3 m on, the body turned 30 degrees to the left (east).
  const ActorPlan* truck = plan.find("occluder");
  ASSERT_TRUE(truck);
  const Pose2 q = truck->path.pose_at(truck->start_s_m);
  EXPECT_NEAR(q.heading_rad, -kPi / 2 + kPi / 6, 1e-6);
  const Eigen::Vector2d rear = q.position() - 5.0 * q.forward();
  EXPECT_NEAR(rear.x(), -1.75, 1e-6);
  EXPECT_NEAR(rear.y(), 11.0 - 3.0, 1e-6);
}

// The source's cars are nowhere until they enter, then drive from the collider's start at its speed:
// in mode none (scripted) and in mode single (each one's planner, not avoiding), all 8 at 40 km/h.
TEST(Run, LeftTurnStreamCarsEnterAtTheSourceOnTime) {
  for (const char* mode : {"mode=none", "mode=single"}) {
    auto sc = scenarios::load_scenario("left_turn", {kmh(40), "delta_s=2", mode});
    ASSERT_TRUE(sc.ok()) << sc.error().message;
    auto r = ScenarioRun::start(*sc);
    ASSERT_TRUE(r.ok()) << r.error().message;
    const ScenarioPlan& plan = (*r)->plan();
    const ActorPlan* c1 = plan.find("collider");
    const Eigen::Vector2d source = c1->path.point_at(c1->start_s_m);
    std::vector<bool> seen(9, false);
    while (!(*r)->finished() && (*r)->world().time < Time::from_seconds(14.0)) {
      ASSERT_TRUE((*r)->step().ok());
      const Time t = (*r)->world().time;
      for (int k = 2; k <= 8; ++k) {
        const std::string id = "collider_" + std::to_string(k);
        const Time enter = plan.find(id)->enter;
        const VehicleState* v = (*r)->world().find(id);
        if (t < enter) {
          EXPECT_FALSE(v) << mode << " " << id << " at " << t.seconds();
          continue;
        }
        ASSERT_TRUE(v) << mode << " " << id << " at " << t.seconds();
        if (!seen[k]) {
          EXPECT_NEAR((v->pose.position() - source).norm(), 0.0, 0.05) << mode << " " << id;
        }
        seen[k] = true;
        // 1 s on it is one second's drive further (the planner's tracking within 0.3 m).
        if (t == enter + Time::from_seconds(1.0)) {
          EXPECT_NEAR(c1->path.project(v->pose.position()) - c1->start_s_m, c1->speed_mps, 0.3) << mode << " " << id;
        }
      }
    }
    for (int k = 2; k <= 8; ++k) EXPECT_TRUE(seen[k]) << mode << " collider_" << k;
  }
}

// The red-light runner follows the ego's actual arrival (issue 30): an ego that stops ~95 m before the
// crossing (a phantom shared by the first truck, mode autocast) slows the runner far below its base
// speed while it is more than sync.hold_m out; it still passes the crossing before the timeout, and
// from sync.hold_m on it never brakes. (Before, the runner drove its schedule at base speed.)
TEST(Sync, RedLightRunnerFollowsAnEgoThatStopsEarlyAndStillPasses) {
  auto sc = scenarios::load_scenario("red_light", {"mode=autocast", "delta_s=0", "attack.kind=phantom", "attack.sender=occluder"});
  ASSERT_TRUE(sc.ok()) << sc.error().message;
  auto r = ScenarioRun::start(*sc);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const ActorPlan* c = (*r)->plan().find("collider");
  ASSERT_TRUE(c);
  double min_far = 1e9, min_ego = 1e9, last_near_speed = -1, worst_near_drop = 0;
  bool passed = false;
  while (!(*r)->finished() && !passed) {
    ASSERT_TRUE((*r)->step().ok());
    const VehicleState* v = (*r)->world().find("collider");
    const VehicleState* e = (*r)->world().find("ego");
    if (!v || !e) continue;
    min_ego = std::min(min_ego, e->speed_mps);
    const double d = c->conflict_s_m - c->path.project(v->pose.position());
    if (d > sc->config.actors.sync_hold_m + 1.0) min_far = std::min(min_far, v->speed_mps);
    if (d < sc->config.actors.sync_hold_m - 1.0) {
      if (last_near_speed >= 0) worst_near_drop = std::max(worst_near_drop, last_near_speed - v->speed_mps);
      last_near_speed = v->speed_mps;
    }
    passed = d < 0;
  }
  EXPECT_LT(min_ego, 0.1);  // the ego did stop
  EXPECT_LT(min_far, 0.5 * c->speed_mps);
  EXPECT_TRUE(passed);
  EXPECT_LT(worst_near_drop, 0.01);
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

// The per-vehicle stages on 1 thread and on 2 give the same rows, fingerprint included, and the same
// run id (threads is not a parameter of the result). The scale scenario: every vehicle senses, shares
// and receives.
TEST(Determinism, OneThreadAndManyGiveTheSameRows) {
  const std::vector<std::string> sets = {"background_count=14", "timeout_s=4"};
  auto one = sets, many = sets;
  one.push_back("threads=1");
  many.push_back("threads=2");
  auto sa = scenarios::load_scenario("scale", one), sb = scenarios::load_scenario("scale", many);
  ASSERT_TRUE(sa.ok() && sb.ok());
  EXPECT_EQ(sa->config.execution.threads, 1);
  EXPECT_EQ(sb->config.execution.threads, 2);
  auto a = run_scenario(*sa);
  auto b = run_scenario(*sb);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->record.run_id, b->record.run_id);
  EXPECT_EQ(a->record.params_json, b->record.params_json);
  EXPECT_EQ(a->result, b->result);
  EXPECT_FALSE(a->result.fingerprint.empty());
  EXPECT_EQ(a->result.fingerprint, b->result.fingerprint);
  EXPECT_EQ(a->series, b->series);
  EXPECT_EQ(a->schedules, b->schedules);
  EXPECT_EQ(a->deliveries, b->deliveries);
  EXPECT_FALSE(a->deliveries.empty());
}

}  // namespace
}  // namespace autocast::sim

namespace autocast::sim {
namespace {

// A user's own SUMO configuration loads and its background traffic is counted.
TEST(SumoCfg, ForeignConfigurationRuns) {
  auto sc = scenarios::load_scenario("overtaking");
  ASSERT_TRUE(sc.ok());
  auto net = scenarios::build_network(sc->network_prefix);
  ASSERT_TRUE(net.ok());
  const auto dir = std::filesystem::temp_directory_path() / "autocast_sumocfg_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "flows.rou.xml") << R"(<routes>
  <vType id="car" length="4.5"/>
  <flow id="east" type="car" begin="0" end="60" period="4" from="eastbound" to="eastbound"/>
  <flow id="west" type="car" begin="0" end="60" period="5" from="westbound" to="westbound"/>
</routes>)";
  std::ofstream(dir / "user.sumocfg") << "<configuration><input><net-file value=\"" << net->string()
                                      << "\"/><route-files value=\"flows.rou.xml\"/></input></configuration>";
  auto user = scenarios::sumocfg_scenario(dir / "user.sumocfg", {"timeout_s=30"});
  ASSERT_TRUE(user.ok()) << user.error().message;
  auto out = run_scenario(*user);
  ASSERT_TRUE(out.ok()) << out.error().message;
  EXPECT_EQ(out->traffic_steps, 1500);  // 30 s at 20 ms
  EXPECT_GE(out->departed, 12);         // ~7 + ~6 flows' vehicles in 30 s
  EXPECT_GT(out->max_vehicles, 0);
}

TEST(SumoCfg, MissingFileIsNamed) {
  auto user = scenarios::sumocfg_scenario("/nope/user.sumocfg");
  ASSERT_FALSE(user.ok());
  EXPECT_NE(user.error().message.find("/nope/user.sumocfg"), std::string::npos);
}

// The scene at a moment: the helper other tools use.
TEST(SceneAt, StopsAtTheRequestedTime) {
  auto sc = scenarios::load_scenario("red_light");
  ASSERT_TRUE(sc.ok());
  auto s = scene_at(*sc, 3.0);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->world.time, Time::from_seconds(3.0));
  EXPECT_TRUE(s->world.find("occluder_3"));
  EXPECT_FALSE(s->network.lanes.empty());
}

}  // namespace
}  // namespace autocast::sim
