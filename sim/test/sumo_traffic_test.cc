// SUMO bridge against the real libsumo (label sumo). One simulation per process: each test starts
// and closes its own, sequentially.
#include "sim/sumo_traffic.h"

#include <gtest/gtest.h>

#include "scenarios/scenario.h"

namespace autocast::sim {
namespace {

std::filesystem::path road_net() {
  auto sc = scenarios::load_scenario("overtaking");
  EXPECT_TRUE(sc.ok());
  auto net = scenarios::build_network(sc->network_prefix);
  EXPECT_TRUE(net.ok()) << net.error().message;
  return *net;
}

TEST(SumoTraffic, ReadsNetworkAndPlacesActorsExactly) {
  SumoOptions o;
  o.net_file = road_net();
  auto t = SumoTraffic::start(o);
  ASSERT_TRUE(t.ok()) << t.error().message;
  auto net = (*t)->read_network();
  ASSERT_TRUE(net.ok());
  const Lane* east = net->find_lane("eastbound_0");
  ASSERT_TRUE(east);
  EXPECT_NEAR(east->shape.front().y(), -1.75, 1e-6);
  ASSERT_TRUE((*t)->add_vtype("car", {"passenger", 4.0, 1.8, 1.5}).ok());
  ASSERT_TRUE((*t)->add_actor("ego", Role::kEgo, "car", {"eastbound"}).ok());
  // Second simulation in the same process is refused.
  EXPECT_FALSE(SumoTraffic::start(o).ok());
  for (int i = 0; i < 10; ++i) {
    // Into the oncoming lane, facing east: our pose is the truth for actors.
    (*t)->place_actor("ego", Pose2{100.0 + i, 1.75, 0.0}, 10.0);
    ASSERT_TRUE((*t)->step().ok());
  }
  const VehicleState* ego = (*t)->world().find("ego");
  ASSERT_TRUE(ego);
  EXPECT_EQ(ego->id.value, 0);
  EXPECT_EQ(ego->role, Role::kEgo);
  EXPECT_NEAR(ego->pose.x_m, 109.0, 1e-9);
  EXPECT_NEAR(ego->pose.y_m, 1.75, 1e-9);
  EXPECT_DOUBLE_EQ(ego->length_m, 4.0);
  EXPECT_EQ((*t)->now(), Time::from_ms(200));
}

TEST(SumoTraffic, BackgroundVehiclesAreReadWithCentreAndHeading) {
  SumoOptions o;
  o.net_file = road_net();
  auto t = SumoTraffic::start(o);
  ASSERT_TRUE(t.ok()) << t.error().message;
  ASSERT_TRUE((*t)->add_vtype("car", {"passenger", 4.0, 1.8, 1.5}).ok());
  ASSERT_TRUE((*t)->add_background("bg", "car", {"westbound"}).ok());
  for (int i = 0; i < 50; ++i) ASSERT_TRUE((*t)->step().ok());
  const VehicleState* bg = (*t)->world().find("bg");
  ASSERT_TRUE(bg);
  EXPECT_NEAR(std::abs(bg->pose.heading_rad), kPi, 1e-6);  // westbound
  EXPECT_NEAR(bg->pose.y_m, 1.75, 1e-6);
  EXPECT_GT(bg->speed_mps, 0.0);
  // Centre is half a length behind the front bumper, i.e. east of it for a westbound car.
  EXPECT_LT(bg->pose.x_m, 600.0 - 2.0 + 1e-9);
}

TEST(SumoTraffic, MissingNetworkIsAClearError) {
  SumoOptions o;
  o.net_file = "/nonexistent/road.net.xml";
  auto t = SumoTraffic::start(o);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find("/nonexistent/road.net.xml"), std::string::npos);
}

}  // namespace
}  // namespace autocast::sim

namespace autocast::sim {
namespace {

// SUMO's messages, as it prints them, folded to one line with the file, line and column (issue 35).
TEST(FoldSumoErrors, OneLineWithFileLineAndColumn) {
  EXPECT_EQ(fold_sumo_errors("Error: expected end of tag 'poly'\n In file 'a/b.poly.xml'\n At line/column 6/3.\n"
                             "Quitting (on error).\n"),
            "expected end of tag 'poly' (a/b.poly.xml, line 6, column 3)");
  // The configuration parser's place comes as an error line of its own.
  EXPECT_EQ(fold_sumo_errors("Error: unexpected end of input\nError:  (At line/column 6/15).\n"
                             "Error: Could not load configuration 'junction.sumocfg'.\nQuitting (on error).\n"),
            "unexpected end of input (line 6, column 15); Could not load configuration 'junction.sumocfg'.");
  EXPECT_EQ(fold_sumo_errors("Warning: something\nError: File 'x.net.xml' is not accessible.\n"),
            "File 'x.net.xml' is not accessible.");
  EXPECT_EQ(fold_sumo_errors("Loading done.\n"), "");
}

}  // namespace
}  // namespace autocast::sim
