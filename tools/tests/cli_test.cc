// The `autocast` executable end to end: exit codes, one-line errors, and nothing written on bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "tools/tests/cli_runner.h"

namespace {
namespace fs = std::filesystem;

using Result = autocast::test::CliResult;
Result run(const std::string& args) { return autocast::test::run_cli(args); }
fs::path temp_db(const std::string& name) { return autocast::test::fresh_temp_path("autocast_cli_test", name); }

struct BadInput {
  std::string args;
  std::string message_part;
};

class CliRejects : public ::testing::TestWithParam<BadInput> {};

TEST_P(CliRejects, WithOneLineExitTwoAndNoRow) {
  const fs::path db = temp_db("bad.sqlite");
  const Result r = run(GetParam().args + " --db " + db.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(GetParam().message_part), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  // Nothing stored: either no file at all or a store without runs.
  if (fs::exists(db)) {
    const Result runs = run("runs --db " + db.string());
    EXPECT_NE(runs.out.find("0 runs"), std::string::npos) << runs.out;
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, CliRejects, ::testing::Values(
    BadInput{"run --scenario roundabout", "unknown scenario 'roundabout'"},
    BadInput{"run --scenario red_light --set warp=1", "unknown parameter 'warp'"},
    BadInput{"run --scenario red_light --set delta_s=soon", "delta_s = 'soon': expected a number"},
    BadInput{"run --scenario red_light --set ego_speed_kmh=-10", "ego_speed_kmh = -10: expected a number > 0"},
    BadInput{"run --scenario red_light --set step_ms=0", "step_ms = 0: expected an integer > 0"},
    BadInput{"run --scenario red_light --set radio.mac=aloha", "radio.mac = aloha: expected one of tdma, csma, sps"},
    BadInput{"run --scenario " AUTOCAST_SOURCE_DIR "/tools/tests/data/malformed.toml", "malformed.toml:3:"},
    BadInput{"run --scenario " AUTOCAST_SOURCE_DIR "/tools/tests/data/missing_net.toml", "missing SUMO file"},
    BadInput{"run --sumocfg /nonexistent/user.sumocfg", "/nonexistent/user.sumocfg: file not found"}));

TEST(Cli, RunStoresOneRowAndPrintsJson) {
  const fs::path db = temp_db("ok.sqlite");
  const Result r = run("run --scenario left_turn --set delta_s=2 --json --db " + db.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* key : {"\"run_id\"", "\"scenario\":\"left_turn\"", "\"mode\":\"none\"", "\"outcome\"",
                          "\"closest_distance_m\"", "\"wall_s\"", "\"sim_s\""})
    EXPECT_NE(r.out.find(key), std::string::npos) << key << " in " << r.out;
  const Result runs = run("runs --db " + db.string());
  EXPECT_NE(runs.out.find("1 runs"), std::string::npos) << runs.out;
  EXPECT_NE(runs.out.find(" build "), std::string::npos) << runs.out;  // the column header
  const Result json = run("runs --json --db " + db.string());
  EXPECT_NE(json.out.find("\"build\": \""), std::string::npos) << json.out;
}

TEST(Cli, ScenariosListsAllThreeWithParameters) {
  const Result r = run("scenarios");
  ASSERT_EQ(r.code, 0);
  for (const char* s : {"overtaking", "left_turn", "red_light", "collider_speed_kmh", "delta_s"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

}  // namespace
