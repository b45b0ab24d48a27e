#include "scenarios/scenario.h"

#include <gtest/gtest.h>

#include <fstream>

namespace autocast::scenarios {
namespace {
namespace fs = std::filesystem;

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "autocast_scenario_test";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

TEST(Scenario, BuiltinsLoad) {
  const auto names = builtin_scenarios();
  ASSERT_EQ(names, (std::vector<std::string>{"left_turn", "overtaking", "red_light", "scale"}));
  for (const auto& n : names) {
    auto sc = load_scenario(n);
    ASSERT_TRUE(sc.ok()) << sc.error().message;
    EXPECT_EQ(sc->name, n);
    EXPECT_TRUE(sc->find_actor("ego"));
    EXPECT_TRUE(sc->find_actor("collider"));
    if (n != "scale") {  // the load scenario has background traffic instead
      EXPECT_TRUE(sc->find_actor("occluder"));
    }
  }
}

// The load scenario: every approach's straight and right-turn routes, a kept background count.
TEST(Scenario, ScaleKeepsItsBackgroundOnEightRoutes) {
  auto sc = load_scenario("scale", {"background_count=98"});
  ASSERT_TRUE(sc.ok()) << sc.error().message;
  EXPECT_EQ(sc->background.routes.size(), 8u);
  EXPECT_EQ(sc->background.routes[2], (std::vector<std::string>{"N_in", "S_out"}));
  EXPECT_TRUE(sc->config.background.enabled);
  EXPECT_EQ(sc->config.background.count, 98);
  auto lt = load_scenario("left_turn");
  ASSERT_TRUE(lt.ok());
  EXPECT_EQ(lt->background.routes, (std::vector<std::vector<std::string>>{lt->background.edges}));
  EXPECT_EQ(lt->config.background.count, 0);
}

// threads changes how a run executes, not what it computes: not in the parameters' JSON (the run id).
TEST(Scenario, ThreadsIsNotPartOfTheRunParameters) {
  auto a = load_scenario("left_turn", {"threads=1"}), b = load_scenario("left_turn", {"threads=3"});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->params.to_json(), b->params.to_json());
  EXPECT_EQ(a->params.to_json().find("threads"), std::string::npos);
  EXPECT_EQ(a->config.execution.threads, 1);
  EXPECT_EQ(b->config.execution.threads, 3);
}

TEST(Scenario, RedLightExpandsTheTruckRow) {
  auto sc = load_scenario("red_light");
  ASSERT_TRUE(sc.ok());
  const ActorSpec* second = sc->find_actor("occluder_2");
  ASSERT_TRUE(second);

  EXPECT_DOUBLE_EQ(second->position_m, sc->find_actor("occluder")->position_m - 10.5);  // 10 m truck + 0.5 m gap
}

TEST(Scenario, SetOverridesFileParams) {
  auto sc = load_scenario("left_turn", {"collider_speed_kmh=40", "delta_s=2"});
  ASSERT_TRUE(sc.ok()) << sc.error().message;
  EXPECT_DOUBLE_EQ(sc->params.get_double("collider_speed_kmh"), 40.0);
  EXPECT_DOUBLE_EQ(sc->params.get_double("delta_s"), 2.0);
  EXPECT_DOUBLE_EQ(sc->params.get_double("timeout_s"), 60.0);  // from the file
}

TEST(Scenario, UnknownScenarioListsTheBuiltins) {
  auto sc = load_scenario("roundabout");
  ASSERT_FALSE(sc.ok());
  EXPECT_NE(sc.error().message.find("unknown scenario 'roundabout'"), std::string::npos);
  EXPECT_NE(sc.error().message.find("left_turn, overtaking, red_light"), std::string::npos);
}

TEST(Scenario, StepMustDivideTheDecisionInterval) {
  auto sc = load_scenario("overtaking", {"step_ms=30"});
  ASSERT_FALSE(sc.ok());
  EXPECT_NE(sc.error().message.find("divisor of 100"), std::string::npos);
}

TEST(Scenario, MalformedTomlReportsLineAndColumn) {
  const auto p = write_temp("bad.toml", "name = \"x\"\nnetwork = \n");
  auto sc = load_scenario(p.string());
  ASSERT_FALSE(sc.ok());
  EXPECT_NE(sc.error().message.find("bad.toml:2:"), std::string::npos) << sc.error().message;
  EXPECT_NE(sc.error().message.find("TOML parse error"), std::string::npos);
}

TEST(Scenario, MissingSumoFileIsNamed) {
  const auto p = write_temp("nonet.toml", "name = \"x\"\nnetwork = \"nowhere/road\"\n[[actors]]\n");
  auto sc = load_scenario(p.string());
  ASSERT_FALSE(sc.ok());
  EXPECT_NE(sc.error().message.find("missing SUMO file"), std::string::npos) << sc.error().message;
  EXPECT_NE(sc.error().message.find("nowhere/road.nod.xml"), std::string::npos);
}

TEST(Scenario, OverlongPathsAreErrorsNotExceptions) {  // found by tools/fuzz (sweep_toml)
  const std::string name(5000, 'a');
  auto by_name = load_scenario(name);
  ASSERT_FALSE(by_name.ok());
  EXPECT_NE(by_name.error().message.find("unknown scenario"), std::string::npos);
  EXPECT_FALSE(load_scenario(name + ".toml").ok());
  EXPECT_FALSE(sumocfg_scenario(name + ".sumocfg").ok());
  auto net = load_scenario(write_temp("long_net.toml", "name = \"x\"\nnetwork = \"" + name + "\"\n").string());
  ASSERT_FALSE(net.ok());
  EXPECT_NE(net.error().message.find("missing SUMO file"), std::string::npos) << net.error().message;
}

TEST(Scenario, UnknownKeyInFileIsRejected) {
  const fs::path src = scenario_dir() / "overtaking" / "scenario.toml";
  std::ifstream in(src);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("seed = 1"), 8, "sed = 1");
  const fs::path p = scenario_dir() / "overtaking" / "typo_test.toml";  // beside the net, for the relative path
  std::ofstream(p) << text;
  auto sc = load_scenario(p.string());
  fs::remove(p);
  ASSERT_FALSE(sc.ok());
  EXPECT_NE(sc.error().message.find("unknown parameter 'sed'"), std::string::npos) << sc.error().message;
  EXPECT_NE(sc.error().message.find("typo_test.toml:"), std::string::npos);
}

// The overtaking stream keeps its lane (the reference's lane-following cars); the ego does not.
TEST(Scenario, TheOncomingStreamKeepsItsLane) {
  auto sc = load_scenario("overtaking");
  ASSERT_TRUE(sc.ok());
  for (const char* id : {"collider", "collider_2", "collider_3"}) {
    ASSERT_TRUE(sc->find_actor(id)) << id;
    EXPECT_TRUE(sc->find_actor(id)->keep_lane) << id;
  }
  EXPECT_FALSE(sc->find_actor("ego")->keep_lane);
  const fs::path src = scenario_dir() / "overtaking" / "scenario.toml";
  std::ifstream in(src);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("keep_lane = true"), 16, "keep_lane = \"yes\"");
  const fs::path p = scenario_dir() / "overtaking" / "keep_lane_test.toml";
  std::ofstream(p) << text;
  auto bad = load_scenario(p.string());
  fs::remove(p);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("keep_lane"), std::string::npos) << bad.error().message;
}

// A built-in scenario's text with `from` replaced by `to`, loaded from beside its network.
Expected<Scenario> load_edited(const std::string& scenario, const std::string& from, const std::string& to) {
  const fs::path src = scenario_dir() / scenario / "scenario.toml";
  std::ifstream in(src);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  const fs::path p = scenario_dir() / scenario / "edited_test.toml";
  std::ofstream(p) << text;
  auto sc = load_scenario(p.string());
  fs::remove(p);
  return sc;
}

// The reference's adaptive actors (issue 30): the red-light runner tracks the ego, the left-turn
// collider leads a stream of up to 7 more and the opposite truck has begun its turn.
TEST(Scenario, TheReferenceActorsAreDeclared) {
  auto rl = load_scenario("red_light");
  ASSERT_TRUE(rl.ok()) << rl.error().message;
  EXPECT_EQ(rl->find_actor("collider")->sync, "ego");
  EXPECT_EQ(rl->find_actor("ego")->sync, "");
  auto lt = load_scenario("left_turn");
  ASSERT_TRUE(lt.ok()) << lt.error().message;
  EXPECT_EQ(lt->config.run.timeout, Time::from_seconds(60.0));  // the source runs late (scenario.toml)
  EXPECT_EQ(lt->find_actor("occluder")->heading_deg, 30.0);
  EXPECT_EQ(lt->find_actor("occluder")->past_end_m, 3.0);  // just inside the junction
  EXPECT_TRUE(lt->find_actor("collider")->source);
  for (int k = 2; k <= 8; ++k) {
    const ActorSpec* f = lt->find_actor("collider_" + std::to_string(k));
    ASSERT_TRUE(f) << k;
    EXPECT_EQ(f->follower, k - 1);
    EXPECT_EQ(f->gap_m, 20.0);
    EXPECT_TRUE(f->source);
    EXPECT_FALSE(f->avoid);
  }
  // Overtaking's stream keeps its cars behind the collider.
  auto ot = load_scenario("overtaking");
  ASSERT_TRUE(ot.ok()) << ot.error().message;
  EXPECT_FALSE(ot->find_actor("collider_2")->source);
  EXPECT_FALSE(lt->find_actor("collider_9"));
}

TEST(Scenario, SyncAndHeadingAreChecked) {
  auto bad_sync = load_edited("red_light", "sync = \"ego\"", "sync = \"collider\"");
  ASSERT_FALSE(bad_sync.ok());
  EXPECT_NE(bad_sync.error().message.find("sync = 'collider': expected \"ego\""), std::string::npos) << bad_sync.error().message;
  auto ego_sync = load_edited("red_light", "speed = \"ego_speed_kmh\"", "speed = \"ego_speed_kmh\"\nsync = \"ego\"");
  ASSERT_FALSE(ego_sync.ok());
  EXPECT_NE(ego_sync.error().message.find("actor ego: sync"), std::string::npos) << ego_sync.error().message;
  auto moving = load_edited("left_turn", "speed = \"ego_speed_kmh\"", "speed = \"ego_speed_kmh\"\nheading_deg = 10.0");
  ASSERT_FALSE(moving.ok());
  EXPECT_NE(moving.error().message.find("heading_deg = 10.000000: expected -90..90 degrees, on a static actor"), std::string::npos)
      << moving.error().message;
  auto too_far = load_edited("left_turn", "heading_deg = 30.0", "heading_deg = 120.0");
  ASSERT_FALSE(too_far.ok());
  EXPECT_NE(too_far.error().message.find("heading_deg"), std::string::npos);
}

TEST(Scenario, StreamAndPastEndAreChecked) {
  auto bad = load_edited("left_turn", "stream = \"source\"", "stream = \"spring\"");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("stream = 'spring': expected \"behind\" or \"source\""), std::string::npos) << bad.error().message;
  auto alone = load_edited("left_turn", "count = 8", "count = 1");
  ASSERT_FALSE(alone.ok());
  EXPECT_NE(alone.error().message.find("on the collider with count > 1"), std::string::npos) << alone.error().message;
  auto both = load_edited("left_turn", "past_end_m = 3.0", "past_end_m = 3.0\nposition_m = -1.0");
  ASSERT_FALSE(both.ok());
  EXPECT_NE(both.error().message.find("past_end_m = 3.000000: expected 0..50 m, on a static actor without position_m"), std::string::npos)
      << both.error().message;
  auto negative = load_edited("left_turn", "past_end_m = 3.0", "past_end_m = -2.0");
  ASSERT_FALSE(negative.ok());
  EXPECT_NE(negative.error().message.find("past_end_m = -2.000000"), std::string::npos) << negative.error().message;
}

TEST(Network, NetconvertBuildsAndCaches) {
  auto sc = load_scenario("overtaking");
  ASSERT_TRUE(sc.ok());
  auto net = build_network(sc->network_prefix);
  ASSERT_TRUE(net.ok()) << net.error().message;
  EXPECT_TRUE(fs::exists(*net));
  auto again = build_network(sc->network_prefix);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*net, *again);
}

}  // namespace
}  // namespace autocast::scenarios
