#include "scenarios/sweep.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "scenarios/scenario.h"

namespace autocast::scenarios {
namespace {

std::string write(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

TEST(Sweep, DefaultNhtsaSweepHas306Runs) {
  auto spec = load_sweep((scenario_dir() / "sweeps" / "nhtsa.toml").string());
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  auto runs = expand_sweep(*spec);
  ASSERT_TRUE(runs.ok()) << runs.error().message;
  EXPECT_EQ(runs->size(), 306u);
  EXPECT_EQ(runs->front().scenario, "overtaking");
  EXPECT_EQ(runs->front().assignments, (std::vector<std::string>{"mode=single", "collider_speed_kmh=20", "delta_s=-2"}));
  EXPECT_EQ(runs->at(16).assignments.back(), "delta_s=2");
}

// Every sweep file shipped loads, expands, and its first and last runs resolve to a scenario (a
// renamed parameter or a value out of range in one of them fails here, not in a user's sweep).
TEST(Sweep, EveryShippedSweepFileLoadsAndItsRunsResolve) {
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(scenario_dir() / "sweeps")) {
    if (entry.path().extension() != ".toml") continue;
    ++files;
    auto spec = load_sweep(entry.path().string());
    ASSERT_TRUE(spec.ok()) << entry.path() << ": " << spec.error().message;
    auto runs = expand_sweep(*spec);
    ASSERT_TRUE(runs.ok()) << entry.path() << ": " << runs.error().message;
    ASSERT_FALSE(runs->empty()) << entry.path();
    for (const SweepRun* r : {&runs->front(), &runs->back()}) {
      auto sc = load_scenario(r->scenario, r->assignments);
      EXPECT_TRUE(sc.ok()) << entry.path() << " run " << r->index << ": " << (sc.ok() ? "" : sc.error().message);
    }
  }
  EXPECT_GE(files, 14);  // the nine here and the five fault sweeps
}

// A sweep over a SUMO configuration of one's own: the path is relative to the sweep file, and every
// run loads as that configuration with its axis values.
TEST(Sweep, ASumocfgScenarioIsFoundBesideTheSweepFile) {
  auto spec = load_sweep((scenario_dir() / "sweeps" / "penetration.toml").string());
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  ASSERT_EQ(spec->scenarios.size(), 1u);
  EXPECT_EQ(spec->scenarios[0], (std::filesystem::path(AUTOCAST_SOURCE_DIR) / "sim/test/data/junction/junction.sumocfg").string());
  auto runs = expand_sweep(*spec);
  ASSERT_TRUE(runs.ok()) << runs.error().message;
  ASSERT_EQ(runs->size(), 8u);
  auto sc = load_scenario(runs->back().scenario, runs->back().assignments);
  ASSERT_TRUE(sc.ok()) << sc.error().message;
  EXPECT_EQ(sc->name, "sumocfg:junction/junction.sumocfg");
  EXPECT_DOUBLE_EQ(sc->config.equip.penetration, 1.0);
  EXPECT_EQ(sc->config.run.seed, 2u);
  const std::string missing = write("sweep_missing_cfg.toml", "scenarios = [\"nowhere/x.sumocfg\"]\n");
  auto bad = load_sweep(missing);
  ASSERT_TRUE(bad.ok());
  auto none = expand_sweep(*bad);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("x.sumocfg: file not found"), std::string::npos) << none.error().message;
}

TEST(Sweep, HugeRangeIsAnErrorNotAnAllocation) {  // found by tools/fuzz (sweep_toml)
  auto spec = load_sweep(write("autocast_huge_range.toml",
                               "scenarios = [\"red_light\"]\n[axes]\ndelta_s = { from = 0.0, to = 1e12, step = 1.0 }\n"));
  ASSERT_FALSE(spec.ok());
  EXPECT_NE(spec.error().message.find("more than 100000 values"), std::string::npos) << spec.error().message;
  auto nan = load_sweep(write("autocast_nan_range.toml",
                              "scenarios = [\"red_light\"]\n[axes]\ndelta_s = { from = -inf, to = inf, step = 1.0 }\n"));
  EXPECT_FALSE(nan.ok());
}

TEST(Sweep, OverlongPathsAreErrorsNotExceptions) {  // found by tools/fuzz (sweep_toml)
  const std::string name(5000, 'a');
  EXPECT_FALSE(load_sweep(name + ".toml").ok());
  auto spec = load_sweep(write("autocast_long_scenario.toml", "scenarios = [\"" + name + "\"]\n"));
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  auto runs = expand_sweep(*spec);
  ASSERT_FALSE(runs.ok());
  EXPECT_NE(runs.error().message.find("unknown scenario"), std::string::npos);
}

TEST(Sweep, ExpansionBeyondTheRunLimitIsAnError) {
  SweepSpec spec;
  spec.file = "big.toml";
  spec.scenarios = {"red_light", "left_turn"};
  for (const char* key : {"delta_s", "collider_speed_kmh", "ego_speed_kmh", "seed"}) {
    SweepAxis axis{key, {}};
    for (int i = 1; i <= 40; ++i) axis.values.push_back(std::to_string(i));
    spec.axes.push_back(axis);
  }
  auto runs = expand_sweep(spec);  // 2 x 40^4 = 5.12 M runs
  ASSERT_FALSE(runs.ok());
  EXPECT_NE(runs.error().message.find("more than 1000000 runs"), std::string::npos) << runs.error().message;
  spec.axes.push_back(SweepAxis{"mode", {}});
  EXPECT_FALSE(expand_sweep(spec).ok());  // an empty axis: an error, not an out-of-range read
}

TEST(Sweep, ShardsCoverEveryRunExactlyOnce) {
  auto spec = load_sweep((scenario_dir() / "sweeps" / "nhtsa.toml").string());
  ASSERT_TRUE(spec.ok());
  auto runs = expand_sweep(*spec);
  ASSERT_TRUE(runs.ok());
  std::multiset<std::size_t> seen;
  for (int i = 0; i < 4; ++i)
    for (const auto& r : shard(*runs, i, 4)) seen.insert(r.index);
  EXPECT_EQ(seen.size(), runs->size());
  for (std::size_t k = 0; k < runs->size(); ++k) EXPECT_EQ(seen.count(k), 1u);
}

TEST(Sweep, BadFilesGiveClearErrors) {
  struct Case { std::string text, part; };
  const std::vector<Case> cases = {
      {"scenarios = [\"red_light\"]\n[axes]\nwarp = [1, 2]\n", "axes.warp: unknown parameter"},
      {"scenarios = [\"red_light\"]\n[axes]\ndelta_s = []\n", "axes.delta_s: empty list"},
      {"scenarios = []\n", "scenarios: expected a non-empty list"},
      {"scenarios = [\"red_light\"]\n[axes]\ndelta_s = { from = 1, to = 0, step = 0.5 }\n", "expected { from"},
  };
  for (const auto& c : cases) {
    auto spec = load_sweep(write("bad_sweep.toml", c.text));
    ASSERT_FALSE(spec.ok()) << c.text;
    EXPECT_NE(spec.error().message.find(c.part), std::string::npos) << spec.error().message;
  }
  auto spec = load_sweep(write("bad_value.toml", "scenarios = [\"red_light\"]\n[axes]\nego_speed_kmh = [10, -1]\n"));
  ASSERT_TRUE(spec.ok());
  auto runs = expand_sweep(*spec);
  ASSERT_FALSE(runs.ok());
  EXPECT_NE(runs.error().message.find("ego_speed_kmh = -1"), std::string::npos) << runs.error().message;
}

TEST(Sweep, ShardSyntax) {
  int i = 0, n = 0;
  EXPECT_TRUE(parse_shard("2/4", i, n).ok());
  EXPECT_EQ(i, 2);
  EXPECT_EQ(n, 4);
  EXPECT_FALSE(parse_shard("4/4", i, n).ok());
  EXPECT_FALSE(parse_shard("x", i, n).ok());
  EXPECT_FALSE(parse_shard("1/0", i, n).ok());
}

}  // namespace
}  // namespace autocast::scenarios
