// The typed configuration reads every parameter: changing any one of them changes the RunConfig
// (so no key is silently ignored), and cross-field checks name the keys.
#include "scenarios/run_config.h"

#include <gtest/gtest.h>

#include "scenarios/params.h"

namespace autocast::scenarios {
namespace {

// A valid value other than the default.
std::string other_value(const ParamSpec& spec) {
  const std::string def = param_to_string(spec.default_value);
  if (spec.key == "step_ms") return "10";        // must divide interval_ms
  if (spec.key == "interval_ms") return "200";   // a multiple of step_ms
  if (spec.key == "fault.rsu_down_s") return "2:5";
  switch (spec.type) {
    case ParamType::kBool: return def == "true" ? "false" : "true";
    case ParamType::kString:
      for (const auto& c : spec.choices)
        if (c != def) return c;
      return def + "x";
    case ParamType::kInt:
    case ParamType::kDouble: {
      const double x = spec.type == ParamType::kInt ? static_cast<double>(std::get<std::int64_t>(spec.default_value))
                                                    : std::get<double>(spec.default_value);
      // A default at the top of its range (penetration = 1) moves down instead.
      const double candidate = x + 1.0 <= spec.max ? x + 1.0 : x < spec.max ? (x + spec.max) / 2.0 : (x + spec.min) / 2.0;
      return param_to_string(spec.type == ParamType::kInt ? ParamValue{static_cast<std::int64_t>(candidate)} : ParamValue{candidate});
    }
  }
  return def;
}

TEST(RunConfig, DefaultsResolve) {
  const auto c = resolve_config(Params{});
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->mode, "none");
  EXPECT_EQ(c->run.decision_interval, Time::from_ms(100));
  EXPECT_EQ(c->radio.mac, "tdma");
  EXPECT_DOUBLE_EQ(c->radio.rate_bps, 7.2e6);
  EXPECT_EQ(c->cooperation.inbox_lifetime, Time::from_ms(1500));
  EXPECT_EQ(c->perception.phase, LidarPhase::kAligned);
}

TEST(RunConfig, EveryParameterChangesTheConfig) {
  const RunConfig base = *resolve_config(Params{});
  for (const auto& spec : param_schema()) {
    Params p;
    const std::string v = other_value(spec);
    ASSERT_TRUE(p.set_text(spec.key, v, "test").ok()) << spec.key << " = " << v;
    const auto c = resolve_config(p);
    ASSERT_TRUE(c.ok()) << spec.key << ": " << c.error().message;
    EXPECT_FALSE(*c == base) << spec.key << " = " << v << " is not read into the RunConfig";
  }
}

TEST(RunConfig, RsuOutageWindow) {
  Params p;
  ASSERT_TRUE(p.set_text("fault.rsu_down_s", "2:5.5", "--set").ok());
  const auto c = resolve_config(p);
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_FALSE(c->fault.rsu_down(Time::from_seconds(1.99)));
  EXPECT_TRUE(c->fault.rsu_down(Time::from_seconds(2.0)));
  EXPECT_FALSE(c->fault.rsu_down(Time::from_seconds(5.5)));
  for (const char* bad : {"5", "5:2", "a:3", "-1:2", "1:nan", "1:2:3"}) {
    Params q;
    ASSERT_TRUE(q.set_text("fault.rsu_down_s", bad, "--set").ok());
    const auto r = resolve_config(q);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.error().message.find(std::string("fault.rsu_down_s = '") + bad + "'"), std::string::npos) << r.error().message;
  }
}

TEST(RunConfig, RsuListOfJunctionsCoordinatesAndGeoPositions) {
  Params p;
  ASSERT_TRUE(p.set_text("rsu", "C; 120.5,-80 ;geo:48.1,11.5;J_7;", "--set").ok());
  const auto c = resolve_config(p);
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->cooperation.rsu, RsuPlacement::kList);
  using K = RsuItem::Kind;
  const std::vector<RsuItem> want{{K::kJunction, "C", 0, 0, "C"}, {K::kMap, "", 120.5, -80, "120.5,-80"},
                                  {K::kGeo, "", 48.1, 11.5, "geo:48.1,11.5"}, {K::kJunction, "J_7", 0, 0, "J_7"}};
  EXPECT_EQ(c->cooperation.rsu_list, want);
  EXPECT_DOUBLE_EQ(c->cooperation.cluster_cell_m, 300.0);  // 2 x radio.domain_radius_m
  for (const auto& [value, kind] : std::vector<std::pair<const char*, RsuPlacement>>{
           {"auto", RsuPlacement::kAuto}, {"junction", RsuPlacement::kJunction}, {"none", RsuPlacement::kNone}}) {
    Params q;
    ASSERT_TRUE(q.set_text("rsu", value, "--set").ok());
    EXPECT_EQ(resolve_config(q)->cooperation.rsu, kind) << value;
  }
  for (const char* bad : {"", "C;;D", "1,2,3", "1,x", "geo:1", "geo:95,10", "geo:10,181", "nan,1"}) {
    Params q;
    ASSERT_TRUE(q.set_text("rsu", bad, "--set").ok());
    const auto r = resolve_config(q);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.error().message.find(std::string("rsu = '") + bad + "'"), std::string::npos) << r.error().message;
  }
}

TEST(RunConfig, StepMustDivideTheInterval) {
  Params p;
  ASSERT_TRUE(p.set_text("step_ms", "30", "--set").ok());
  const auto c = resolve_config(p);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("step_ms = 30"), std::string::npos) << c.error().message;
  EXPECT_NE(c.error().message.find("interval_ms"), std::string::npos) << c.error().message;
}

TEST(RunConfig, EveryNumericParameterHasItsUnitOrIsDimensionless) {
  for (const auto& spec : param_schema()) {
    if (spec.type != ParamType::kDouble && spec.type != ParamType::kInt) continue;
    EXPECT_EQ(spec.unit, unit_of_key(spec.key)) << spec.key;
  }
  EXPECT_EQ(unit_of_key("radio.rate_mbps"), "Mbps");
  EXPECT_EQ(unit_of_key("planner.max_brake_mps2"), "m/s^2");
  EXPECT_EQ(unit_of_key("background_veh_per_h"), "veh/h");
  EXPECT_EQ(unit_of_key("radio.frames"), "");
}

}  // namespace
}  // namespace autocast::scenarios
