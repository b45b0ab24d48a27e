#include "scenarios/sumo_files.h"

#include <fstream>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace autocast::scenarios
