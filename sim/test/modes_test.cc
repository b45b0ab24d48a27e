// The cooperation-mode registry (sim/modes.h) and the schema it feeds: the `mode`, `scheduler` and
// `radio.mac` keys accept exactly the registered names (plus none for mode), so `--set` and
// `autocast scenarios` follow the tables by themselves. No SUMO, no scene.
#include "sim/modes.h"

#include <gtest/gtest.h>

#include "radio_models/data_plane_mac.h"
#include "scenarios/params.h"
#include "scheduler/registry.h"

namespace autocast::sim {
namespace {

std::vector<std::string> choices_of(const std::string& key) {
  const scenarios::ParamSpec* spec = scenarios::find_param(key);
  EXPECT_NE(spec, nullptr) << key;
  return spec ? spec->choices : std::vector<std::string>{};
}

TEST(Modes, TheSchemaAcceptsNoneAndTheRegisteredModes) {
  std::vector<std::string> expected{scenarios::kNoCooperation};
  for (const ModeEntry& e : registered_modes()) expected.emplace_back(e.name);
  EXPECT_EQ(choices_of("mode"), expected);
  EXPECT_EQ(expected, (std::vector<std::string>{"none", "single", "autocast", "oracle", "cpm"}));
  for (const ModeEntry& e : registered_modes())
    EXPECT_NE(scenarios::find_param("mode")->help.find(std::string(e.name) + " = " + std::string(e.doc)), std::string::npos);
}

TEST(Modes, SchedulerAndMacKeysAcceptTheirRegistries) {
  EXPECT_EQ(choices_of("scheduler"), scheduler::scheduler_names());
  EXPECT_EQ(choices_of("radio.mac"), radio::mac_names());
}

TEST(Modes, EachModeSaysWhetherItFusesAndShares) {
  const scenarios::RunConfig c;
  const ScenarioPlan plan;
  struct Case {
    const char* name;
    bool fuses, shares;
  };
  for (const Case k : {Case{"single", false, false}, Case{"autocast", true, true}, Case{"oracle", true, false}, Case{"cpm", true, false}}) {
    auto e = find_mode(k.name);
    ASSERT_TRUE(e.ok()) << k.name;
    const auto mode = (*e)->make(c, plan);
    EXPECT_EQ(mode->fuses(), k.fuses) << k.name;
    EXPECT_EQ(mode->shares(), k.shares) << k.name;
  }
  auto bad = find_mode("none");  // no cooperation is not a mode
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "mode 'none': expected one of single, autocast, oracle, cpm");
}

}  // namespace
}  // namespace autocast::sim
