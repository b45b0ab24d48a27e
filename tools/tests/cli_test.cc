// The `autocast` executable end to end: exit codes, one-line errors, and nothing written on bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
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
  // Nothing stored, not even an empty database: the store is created only once a run has an outcome.
  EXPECT_FALSE(fs::exists(db)) << r.out;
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
    BadInput{"run --sumocfg /nonexistent/user.sumocfg", "/nonexistent/user.sumocfg: file not found"},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/junction/missing_route.sumocfg --set mode=autocast",
             "missing_route.sumocfg: route-files 'no_such.rou.xml' not found"},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg --set mode=autocast --set penetration=1.5",
             "penetration = 1.5: expected a number >= 0 and <= 1"},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg --set mode=autocast --set penetration=-0.1",
             "penetration = -0.1: expected a number >= 0 and <= 1"},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg --set mode=autocast --set rsu=cluster_head",
             "rsu = cluster_head: a --sumocfg run has no ego"},
    // A polygon file SUMO cannot parse, in both run paths (traffic only, and sensing).
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/buildings/bad_poly.sumocfg",
             "expected end of tag 'poly' (" AUTOCAST_SOURCE_DIR "/sim/test/data/buildings/bad.poly.xml, line 6, column 3)"},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/buildings/bad_poly.sumocfg --set mode=autocast",
             "SUMO cannot load " AUTOCAST_SOURCE_DIR "/sim/test/data/buildings/bad_poly.sumocfg: expected end of tag 'poly' ("},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/buildings/bad_height.sumocfg --set mode=single",
             "bad_height.sumocfg: polygon 'corner': height = 'tall': expected metres >= 0"},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/buildings/buildings.sumocfg --set buildings.default_height_m=0",
             "buildings.default_height_m = 0: expected a number > 0"},
    // --set ego: an id the routes do not define, one that departs after the timeout, a mode that
    // senses nothing, a built-in scenario (it has its own ego).
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg --set mode=autocast --set ego=nobody",
             "ego = nobody (" AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg): no vehicle, trip or flow"},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg --set mode=autocast --set ego=ns.100 --set timeout_s=30",
             "ego = ns.100 (" AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg): departs at 600"},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg --set ego=ns.0",
             "mode none senses and plans nothing"},
    BadInput{"run --scenario left_turn --set mode=autocast --set ego=ns.0", "ego = ns.0: only for --sumocfg runs"},
    // rsu = a list (issue 14 item 3): ';'-separated junction ids, x,y or geo:LAT,LON, checked on the network.
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg --set mode=autocast --set 'rsu=C;Q'",
             "rsu = 'C;Q': item 'Q': no junction 'Q' in junction.net.xml (junctions: C, E, N, S, W)"},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg --set mode=autocast --set rsu=100,abc",
             "rsu = '100,abc': item '100,abc': expected x,y map coordinates in metres"},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg --set mode=autocast --set rsu=geo:48.1",
             "rsu = 'geo:48.1': item 'geo:48.1': expected geo:LAT,LON in degrees"},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg --set mode=autocast --set rsu=geo:48.14,11.57",
             "item 'geo:48.14,11.57': junction.net.xml has no geo reference"},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg --set mode=autocast --set 'rsu=C;900,20'",
             "item '900,20' at (900.0, 20.0) is outside the network's boundary (0.0, 0.0) .. (300.0, 300.0)"},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/results/test/data/geo/geo.sumocfg --set mode=autocast --set rsu=geo:48.2,11.573",
             "item 'geo:48.2,11.573' at ("},
    BadInput{"run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg --set mode=autocast --set 'rsu=C;150,150'",
             "item '150,150' stands where item 1 does"},
    BadInput{"run --scenario red_light --set rsu=none", "rsu = 'none': none and RSU lists are for --sumocfg runs"}));

// An RSU given as latitude,longitude on a geo-referenced network stands there (map frame stored,
// WGS84 again in the GeoJSON export).
TEST(Cli, SumocfgRsuFromLatitudeLongitude) {
  const fs::path db = temp_db("geo_rsu.sqlite");
  const Result r = run("run --sumocfg " AUTOCAST_SOURCE_DIR "/results/test/data/geo/geo.sumocfg --set mode=autocast --set rsu=geo:48.1420,11.5730"
                       " --set lidar.model=VLP-16 --set timeout_s=2 --json --db " + db.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"rsus\":1"), std::string::npos) << r.out;
  const auto at = r.out.find("\"run_id\":\"") + 10;
  const std::string id = r.out.substr(at, r.out.find('"', at) - at);
  const fs::path out = temp_db("geo_rsu.geojson");
  const Result ex = run("export --db " + db.string() + " --run " + id + " --geojson " + out.string());
  ASSERT_EQ(ex.code, 0) << ex.out;
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto rsu = text.find("\"role\":\"rsu\"");
  ASSERT_NE(rsu, std::string::npos);
  const auto point = text.rfind("\"coordinates\":[", rsu);
  ASSERT_NE(point, std::string::npos);
  // Back to WGS84 within ~1 m (1e-5 degrees): the list's position, not a junction's.
  double lon = 0, lat = 0;
  ASSERT_EQ(std::sscanf(text.c_str() + point, "\"coordinates\":[%lf,%lf]", &lon, &lat), 2) << text.substr(point, 80);
  EXPECT_NEAR(lon, 11.5730, 1e-5);
  EXPECT_NEAR(lat, 48.1420, 1e-5);
}

// A SUMO configuration in mode autocast: stored with its awareness ratio, equipped vehicles and RSUs;
// exported as GeoJSON when its network is geo-referenced, refused (exit 2, one line) when not.
TEST(Cli, SumocfgAutocastRunExportsGeoJsonOnlyWithAGeoReference) {
  const fs::path db = temp_db("sumocfg.sqlite");
  const std::string quick = " --set mode=autocast --set penetration=0.5 --set lidar.model=VLP-16 --set timeout_s=4 --json --db ";
  const Result geo = run("run --sumocfg " AUTOCAST_SOURCE_DIR "/results/test/data/geo/geo.sumocfg" + quick + db.string());
  ASSERT_EQ(geo.code, 0) << geo.out;
  EXPECT_NE(geo.out.find("\"mode\":\"autocast\""), std::string::npos) << geo.out;
  EXPECT_NE(geo.out.find("\"rsus\":1"), std::string::npos) << geo.out;  // no traffic light: one at the centre
  const auto id_of = [](const std::string& out) {
    const auto at = out.find("\"run_id\":\"") + 10;
    return out.substr(at, out.find('"', at) - at);
  };
  const fs::path out = temp_db("run.geojson");
  const Result ex = run("export --db " + db.string() + " --run " + id_of(geo.out) + " --geojson " + out.string());
  ASSERT_EQ(ex.code, 0) << ex.out;
  ASSERT_TRUE(fs::exists(out));
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"type\":\"FeatureCollection\""), std::string::npos);
  EXPECT_NE(text.find("\"LineString\""), std::string::npos);
  EXPECT_NE(text.find("\"role\":\"rsu\""), std::string::npos);
  EXPECT_NE(text.find("[11.57"), std::string::npos) << text.substr(0, 400);  // longitudes near the nodes'

  const Result plain = run("run --sumocfg " AUTOCAST_SOURCE_DIR "/sim/test/data/junction/junction.sumocfg" + quick + db.string());
  ASSERT_EQ(plain.code, 0) << plain.out;
  EXPECT_NE(plain.out.find("\"awareness\""), std::string::npos) << plain.out;
  const Result refused = run("export --db " + db.string() + " --run " + id_of(plain.out) + " --force --geojson " + out.string());
  EXPECT_EQ(refused.code, 2) << refused.out;
  EXPECT_NE(refused.out.find("no geo reference"), std::string::npos) << refused.out;
  EXPECT_EQ(std::count(refused.out.begin(), refused.out.end(), '\n'), 1) << refused.out;
}

// A --sumocfg run with buildings renders when its configuration is given again (the store keeps its
// files' digests, not the files); without it, one line saying so and exit 2.
TEST(Cli, SumocfgRunWithBuildingsRendersGivenItsConfiguration) {
  const fs::path db = temp_db("buildings.sqlite");
  const std::string cfg = AUTOCAST_SOURCE_DIR "/sim/test/data/buildings/buildings.sumocfg";
  const Result r = run("run --sumocfg " + cfg + " --set mode=single --set lidar.model=VLP-16 --set timeout_s=1 --json --db " + db.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto at = r.out.find("\"run_id\":\"") + 10;
  const std::string id = r.out.substr(at, r.out.find('"', at) - at);
  const fs::path png = temp_db("buildings.png");
  const Result missing = run("render --db " + db.string() + " --run " + id + " --out " + png.string() + " --at 0.5");
  EXPECT_EQ(missing.code, 2) << missing.out;
  EXPECT_NE(missing.out.find("ran the SUMO configuration 'buildings/buildings.sumocfg': give its path with --sumocfg FILE"), std::string::npos)
      << missing.out;
  EXPECT_EQ(std::count(missing.out.begin(), missing.out.end(), '\n'), 1) << missing.out;
  EXPECT_FALSE(fs::exists(png));
  const Result ok = run("render --db " + db.string() + " --run " + id + " --sumocfg " + cfg + " --view 80,80,220,220 --at 0.5 --out " + png.string());
  ASSERT_EQ(ok.code, 0) << ok.out;
  EXPECT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 1000u);
}

TEST(Cli, RunStoresOneRowAndPrintsJson) {
  const fs::path db = temp_db("ok.sqlite");
  const Result r = run("run --scenario left_turn --set delta_s=2 --json --db " + db.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* key : {"\"run_id\"", "\"scenario\":\"left_turn\"", "\"mode\":\"none\"", "\"outcome\"",
                          "\"closest_distance_m\"", "\"wall_s\"", "\"sim_s\""})
    EXPECT_NE(r.out.find(key), std::string::npos) << key << " in " << r.out;
  const Result runs = run("runs --db " + db.string());
  EXPECT_NE(runs.out.find("1 run in 1 configuration (1 repetition each)"), std::string::npos) << runs.out;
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


// docs/parameters.md is generated (`autocast scenarios --markdown`); a schema change must regenerate it.
TEST(Cli, ParametersDocEqualsScenariosMarkdown) {
  const Result r = run("scenarios --markdown");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(AUTOCAST_SOURCE_DIR "/docs/parameters.md");
  ASSERT_TRUE(in.good()) << "docs/parameters.md is missing";
  const std::string committed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(committed == r.out) << "docs/parameters.md is stale: regenerate it with "
                                     "`build/tools/autocast scenarios --markdown > docs/parameters.md`";
  for (const char* key : {"| `collider_speed_kmh` |", "| `radio.mac` |", "| `left_turn` |"})
    EXPECT_NE(r.out.find(key), std::string::npos) << key;
}

TEST(Cli, ValidateWithoutOutIsBadInput) {
  const Result r = run("validate --quick");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--out"), std::string::npos) << r.out;
}

}  // namespace
