// --set ego on long routes (issue 37), where the planner's grid is a window that moves with the ego:
// - a 10 km motorway, three lanes each way, made here with netgenerate, traffic from randomTrips.py
//   (seed 1), and a vehicle "ego" whose route is the whole eastbound carriageway. The run is cut at
//   timeout_s (a unit test cannot spend the 300 s the whole road takes): the ego must have driven on
//   through several windows, with an outcome.
// - Debian's sumo-tools highway.sumocfg (when installed), the ego merging from the on-ramp: refused
//   before ("6777414 cells exceed the limit of 4000000").
// - a route that needs a lane change half way (a two-lane road whose right lane leads only to an
//   exit), made here with netconvert, with traffic in the target lane: refused before ("the route
//   needs a lane change, which the planner does not make").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "results/metrics.h"
#include "results/report.h"
#include "scenarios/scenario.h"
#include "sim/run.h"

namespace autocast::sim {
namespace {

namespace fs = std::filesystem;

// Writes the motorway scenario into dir; false (with the reason printed) when SUMO's tools fail.
bool make_motorway(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto python = results::find_python("");
  if (!python) return false;
  const std::string gen = "netgenerate --grid --grid.x-number 11 --grid.y-number 1 --grid.x-length 1000 --default.lanenumber 3 "
                          "--default.speed 33.33 --no-turnarounds -o " + (dir / "mw.net.xml").string() + " > /dev/null 2>&1 && " +
                          results::shell_quote(*python) + " /usr/share/sumo/tools/randomTrips.py -n " + (dir / "mw.net.xml").string() +
                          " -o " + (dir / "trips.xml").string() + " -r " + (dir / "routes.rou.xml").string() + " -e 200 -p 4 --seed 1 --fringe-factor 100 --validate > /dev/null 2>&1";
  if (std::system(gen.c_str()) != 0) return false;
  std::ofstream(dir / "ego.rou.xml") << R"(<routes>
  <vehicle id="ego" depart="5" departLane="best" departSpeed="max">
    <route edges="A0B0 B0C0 C0D0 D0E0 E0F0 F0G0 G0H0 H0I0 I0J0 J0K0"/>
  </vehicle>
</routes>
)";
  std::ofstream(dir / "mw.sumocfg") << R"(<configuration>
  <input>
    <net-file value="mw.net.xml"/>
    <route-files value="trips.xml,ego.rou.xml"/>
  </input>
  <time><begin value="0"/><end value="400"/><step-length value="0.1"/></time>
</configuration>
)";
  return true;
}

TEST(LongRouteEgo, DrivesATenKilometreMotorwayThroughAMovingGrid) {
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  const fs::path dir = fs::temp_directory_path() / "autocast_long_route_ego";
  ASSERT_TRUE(make_motorway(dir)) << "netgenerate / randomTrips.py failed (packages sumo, sumo-tools)";
  auto sc = scenarios::sumocfg_scenario(dir / "mw.sumocfg", {"mode=autocast", "penetration=0.2", "seed=1", "timeout_s=40",
                                                              "lidar.model=VLP-16", "ego=ego"});
  ASSERT_TRUE(sc) << sc.error().message;
  auto out = run_scenario(*sc);
  ASSERT_TRUE(out) << out.error().message;
  double x_end = 0, x_start = 1e9;
  for (const auto& r : out->series)
    if (r.actor == "ego") x_end = std::max(x_end, r.x_m), x_start = std::min(x_start, r.x_m);
  std::printf("ego: %s, closest %.2f m, from x = %.0f to %.0f m in %.1f s simulated, wall %.2f s\n",
              results::outcome_name(out->result.outcome), out->result.closest_distance_m, x_start, x_end, out->record.sim_s,
              out->record.wall_s);
  // 35 s after its departure at up to 33 m/s: on past the first window (a few hundred metres).
  EXPECT_GT(x_end - x_start, 700.0);
  EXPECT_NE(out->result.outcome, results::Outcome::kCrash);
  fs::remove_all(dir);
}

TEST(LongRouteEgo, MergesFromTheRampOfSumoToolsHighway) {
  const fs::path cfg = "/usr/share/sumo/tools/game/highway.sumocfg";
  if (!fs::exists(cfg)) GTEST_SKIP() << cfg << " not installed (package sumo-tools)";
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  auto sc = scenarios::sumocfg_scenario(cfg, {"mode=autocast", "penetration=0.3", "seed=1", "timeout_s=20", "ego=ramp.2"});
  ASSERT_TRUE(sc) << sc.error().message;
  auto out = run_scenario(*sc);
  ASSERT_TRUE(out) << out.error().message;
  // The ramp curves round: the distance driven, not the span of x.
  double driven = 0;
  const results::SeriesRow* last = nullptr;
  for (const auto& r : out->series)
    if (r.actor == "ramp.2") {
      if (last) driven += std::hypot(r.x_m - last->x_m, r.y_m - last->y_m);
      last = &r;
    }
  std::printf("ramp.2: %s, closest %.2f m, %.0f m driven, wall %.2f s\n", results::outcome_name(out->result.outcome),
              out->result.closest_distance_m, driven, out->record.wall_s);
  EXPECT_GT(driven, 100.0);  // departed at 3.6 s: driven, not refused
  EXPECT_NE(out->result.outcome, results::Outcome::kCrash);
}

// A -> B -> C two lanes, then at C the right lane only to the exit C -> E, the left lane only on to
// C -> D. An ego in the right lane whose route goes on to D must change lanes on B -> C.
bool make_exit_road(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "x.nod.xml") << R"(<nodes>
  <node id="A" x="0" y="0"/><node id="B" x="300" y="0"/><node id="C" x="600" y="0"/>
  <node id="D" x="900" y="0"/><node id="E" x="880" y="-120"/>
</nodes>
)";
  std::ofstream(dir / "x.edg.xml") << R"(<edges>
  <edge id="AB" from="A" to="B" numLanes="2" speed="20"/><edge id="BC" from="B" to="C" numLanes="2" speed="20"/>
  <edge id="CD" from="C" to="D" numLanes="1" speed="20"/><edge id="CE" from="C" to="E" numLanes="1" speed="20"/>
</edges>
)";
  std::ofstream(dir / "x.con.xml") << R"(<connections>
  <connection from="AB" to="BC" fromLane="0" toLane="0"/><connection from="AB" to="BC" fromLane="1" toLane="1"/>
  <connection from="BC" to="CE" fromLane="0" toLane="0"/><connection from="BC" to="CD" fromLane="1" toLane="0"/>
</connections>
)";
  const std::string conv = "netconvert -n " + (dir / "x.nod.xml").string() + " -e " + (dir / "x.edg.xml").string() + " -x " +
                           (dir / "x.con.xml").string() + " --no-turnarounds --offset.disable-normalization -o " + (dir / "x.net.xml").string() + " > /dev/null 2>&1";
  if (std::system(conv.c_str()) != 0) return false;
  // The ego departs in the right lane, SUMO's strategic lane changing off for it (SUMO would change
  // at once, before the planner takes over); a stream in the left lane (the target lane) from A to D.
  std::ofstream(dir / "x.rou.xml") << R"(<routes>
  <vType id="keeps" lcStrategic="-1" lcSpeedGain="0" lcKeepRight="0"/>
  <route id="on" edges="AB BC CD"/>
  <flow id="left" route="on" begin="0" end="100" vehsPerHour="600" departLane="1" departSpeed="max"/>
  <vehicle id="ego" type="keeps" route="on" depart="6" departLane="0" departSpeed="max"/>
</routes>
)";
  std::ofstream(dir / "x.sumocfg") << R"(<configuration>
  <input><net-file value="x.net.xml"/><route-files value="x.rou.xml"/></input>
  <time><begin value="0"/><end value="200"/><step-length value="0.1"/></time>
</configuration>
)";
  return true;
}

TEST(LongRouteEgo, ChangesLaneWhereTheRouteNeedsIt) {
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  const fs::path dir = fs::temp_directory_path() / "autocast_lane_change_ego";
  ASSERT_TRUE(make_exit_road(dir)) << "netconvert failed (package sumo)";
  auto sc = scenarios::sumocfg_scenario(dir / "x.sumocfg", {"mode=autocast", "penetration=0.3", "seed=1", "timeout_s=90", "ego=ego"});
  ASSERT_TRUE(sc) << sc.error().message;
  auto out = run_scenario(*sc);
  ASSERT_TRUE(out) << out.error().message;  // refused before: lane BC_0 has no connection to edge CD
  double x_end = 0, y_at_end = 0, y_min_bc = 0;
  for (const auto& r : out->series)
    if (r.actor == "ego") {
      if (r.x_m > x_end) x_end = r.x_m, y_at_end = r.y_m;
      if (r.x_m > 300 && r.x_m < 600) y_min_bc = std::min(y_min_bc, r.y_m);
    }
  std::printf("ego: %s, closest %.2f m, min TTC %.2f s, reached x = %.0f m (y %.2f) in %.1f s simulated, wall %.2f s\n",
              results::outcome_name(out->result.outcome), out->result.closest_distance_m, out->result.min_ttc_s,
              x_end, y_at_end, out->record.sim_s, out->record.wall_s);
  EXPECT_LT(y_min_bc, -4.0);             // it was in the right lane (y = -4.8) on B -> C...
  EXPECT_GT(x_end, 650.0);               // ...and drove on toward D (the exit bends away to y = -120)
  EXPECT_NEAR(y_at_end, -1.6, 0.6);      // in C -> D's lane
  EXPECT_EQ(out->result.outcome, results::Outcome::kSafe);  // it reached its route's end without a crash
  fs::remove_all(dir);
}

}  // namespace
}  // namespace autocast::sim
