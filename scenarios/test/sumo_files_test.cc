#include "scenarios/sumo_files.h"

#include <fstream>

#include <gtest/gtest.h>

#include "scenarios/rsu_sites.h"
#include "scenarios/scenario.h"

namespace autocast::scenarios {
namespace {

const std::string kDir = std::string(AUTOCAST_SOURCE_DIR) + "/sim/test/data/junction/";

TEST(SumoFiles, ConfigurationFilesResolvedAgainstItsDirectory) {
  auto f = read_sumocfg(kDir + "junction.sumocfg");
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_EQ(f->net.filename(), "junction.net.xml");
  ASSERT_EQ(f->routes.size(), 1u);
  EXPECT_TRUE(std::filesystem::exists(f->routes[0]));
  EXPECT_TRUE(f->additionals.empty());
}

TEST(SumoFiles, MissingFileNamesConfigurationOptionAndFile) {
  auto f = read_sumocfg(kDir + "missing_route.sumocfg");
  ASSERT_FALSE(f);
  EXPECT_NE(f.error().message.find("missing_route.sumocfg: route-files 'no_such.rou.xml' not found"), std::string::npos)
      << f.error().message;
  auto sc = sumocfg_scenario(kDir + "missing_route.sumocfg");
  ASSERT_FALSE(sc);
  EXPECT_NE(sc.error().message.find("no_such.rou.xml"), std::string::npos);
}

TEST(SumoFiles, CommentedOutOptionsAreIgnored) {
  const std::string path = testing::TempDir() + "/commented.sumocfg";
  {
    std::ofstream out(path);
    out << "<configuration><!-- <net-file value=\"gone.net.xml\"/> -->\n<net-file value=\"" << kDir
        << "junction.net.xml\"/></configuration>\n";
  }
  auto f = read_sumocfg(path);
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_EQ(f->net.filename(), "junction.net.xml");
}

TEST(SumoFiles, LocationOfANetworkWithoutGeoReference) {
  auto loc = read_net_location(kDir + "junction.net.xml");
  ASSERT_TRUE(loc) << loc.error().message;
  EXPECT_EQ(loc->proj, "!");
  EXPECT_DOUBLE_EQ(loc->offset_x_m, 150.0);
  EXPECT_DOUBLE_EQ(loc->conv[2], 300.0);
}

TEST(SumoFiles, JunctionsWithoutInternalOnesInFileOrder) {
  auto js = read_net_junctions(kDir + "junction.net.xml");
  ASSERT_TRUE(js) << js.error().message;
  std::vector<std::string> ids;
  for (const auto& j : *js) ids.push_back(j.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"C", "E", "N", "S", "W"}));
  EXPECT_EQ((*js)[0].type, "traffic_light");
  EXPECT_DOUBLE_EQ((*js)[0].x_m, 150.0);
  EXPECT_DOUBLE_EQ((*js)[1].x_m, 300.0);  // E
  EXPECT_DOUBLE_EQ((*js)[2].y_m, 300.0);  // N
}

TEST(SumoFiles, RsuSitesResolvedOnTheNetwork) {
  using K = RsuItem::Kind;
  auto sites = resolve_rsu_sites({{K::kJunction, "N", 0, 0, "N"}, {K::kMap, "", 10, 20, "10,20"}}, "N;10,20", kDir + "junction.net.xml");
  ASSERT_TRUE(sites) << sites.error().message;
  EXPECT_EQ(*sites, (std::vector<RsuSite>{{"N", 150, 300}, {"", 10, 20}}));
  // A geo position through the network's UTM <location>, and back inside its convBoundary.
  const std::string geo_net = std::string(AUTOCAST_SOURCE_DIR) + "/results/test/data/geo/geo.net.xml";
  auto g = resolve_rsu_sites({{K::kGeo, "", 48.142, 11.573, "geo:48.142,11.573"}}, "geo:48.142,11.573", geo_net);
  ASSERT_TRUE(g) << g.error().message;
  EXPECT_GT((*g)[0].x_m, 0.0);
  EXPECT_LT((*g)[0].x_m, 431.42);
  EXPECT_GT((*g)[0].y_m, 0.0);
  EXPECT_LT((*g)[0].y_m, 459.48);
}

}  // namespace
}  // namespace autocast::scenarios
