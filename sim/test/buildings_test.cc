// Buildings from a SUMO configuration's polygons (issue 14): building* polygons of the additional-files
// become extruded prisms that hide vehicles from the LiDAR and make radio links NLOS; grass, parking lots
// and open lines do not. The scenario is sim/test/data/buildings: two cars standing 100 m up the south
// and the west arm of the junction of sim/test/data/junction, with a 25 m building at the corner
// between them (buildings.sumocfg), grass there instead (grass.sumocfg) or nothing (open.sumocfg).
#include <gtest/gtest.h>

#include <map>

#include "perception/lidar.h"
#include "perception/scene.h"
#include "radio_models/medium.h"
#include "scenarios/scenario.h"
#include "sim/run.h"

namespace autocast::sim {
namespace {

const std::string kData = std::string(AUTOCAST_SOURCE_DIR) + "/sim/test/data/buildings/";

// The network and world one step in: both cars are in.
SceneAt at_start(const std::string& cfg, std::vector<std::string> sets = {}) {
  auto sc = scenarios::sumocfg_scenario(kData + cfg, sets);
  EXPECT_TRUE(sc) << sc.error().message;
  auto at = scene_when(*sc, [](const WorldSnapshot& w, const ScenarioPlan&) { return w.find("south") && w.find("west"); });
  EXPECT_TRUE(at) << at.error().message;
  EXPECT_TRUE(at->world.find("south") && at->world.find("west"));
  return std::move(*at);
}

std::map<std::string, double> heights(const RoadNetwork& net) {
  std::map<std::string, double> h;
  for (const auto& b : net.buildings) h[b.id] = b.height_m;
  return h;
}

struct View {
  int lidar_points = 0;  // the south car's LiDAR points on the west car
  radio::LinkState link = radio::LinkState::kLos;
};

// One LiDAR revolution of the south car, and the radio link state between the two cars' antennas as
// the run's medium computes it (radio.link_state of the configuration) on the same scene.
View south_sees_west(const SceneAt& at, const scenarios::RunConfig& config) {
  const VehicleState* south = at.world.find("south");
  const VehicleState* west = at.world.find("west");
  View v;
  if (!south || !west) return v;
  auto scene = perception::Scene::build(at.network);
  EXPECT_TRUE(scene) << scene.error().message;
  EXPECT_TRUE((*scene)->update(at.world).ok());
  perception::LidarConfig lc;  // HDL-64E at its datasheet resolution
  lc.mount_above_roof_m = config.perception.mount_m;
  auto ls = perception::Lidar::create(lc, 1, south->id);
  auto lw = perception::Lidar::create(lc, 1, west->id);
  EXPECT_TRUE(ls && lw);
  const auto cloud = ls->scan(**scene, *south, at.world.time);
  for (const auto& tag : cloud.tags) v.lidar_points += tag.kind == perception::HitKind::kVehicle && tag.vehicle == west->id;
  radio::MediumConfig mc;
  mc.state_source = config.radio.link_state;
  radio::Medium medium(2, mc);
  const std::vector<Eigen::Vector3d> antennas = {ls->sensor_pose(*south).translation(), lw->sensor_pose(*west).translation()};
  medium.update_links(antennas, scene->get());
  v.link = medium.state(0, 1);
  return v;
}

scenarios::RunConfig config_of(const std::string& cfg, std::vector<std::string> sets = {}) {
  auto sc = scenarios::sumocfg_scenario(kData + cfg, sets);
  EXPECT_TRUE(sc) << sc.error().message;
  return sc->config;
}

TEST(Buildings, CornerBuildingHidesTheCrossingCarFromTheLidarAndMakesTheLinkNlos) {
  ASSERT_EQ(config_of("buildings.sumocfg").radio.link_state, radio::LinkStateSource::kGeometry);  // the default
  const View with = south_sees_west(at_start("buildings.sumocfg"), config_of("buildings.sumocfg"));
  const View open = south_sees_west(at_start("open.sumocfg"), config_of("open.sumocfg"));
  const View grass = south_sees_west(at_start("grass.sumocfg"), config_of("grass.sumocfg"));
  std::printf("south car's LiDAR points on the west car: building %d, none %d, grass %d\n", with.lidar_points,
              open.lidar_points, grass.lidar_points);
  EXPECT_EQ(with.lidar_points, 0);
  EXPECT_EQ(with.link, radio::LinkState::kNlos);
  EXPECT_GT(open.lidar_points, 20);
  EXPECT_EQ(open.link, radio::LinkState::kLos);
  // Grass at the same place blocks nothing.
  EXPECT_EQ(grass.lidar_points, open.lidar_points);
  EXPECT_EQ(grass.link, radio::LinkState::kLos);
}

TEST(Buildings, HeightFromHeightThenLevelsThenDefault) {
  const auto h = heights(at_start("buildings.sumocfg").network);
  // grass, parking, the open line and the two-point sliver are not buildings; the closed outline is.
  EXPECT_EQ(h, (std::map<std::string, double>{{"corner", 25.0}, {"levels", 12.0}, {"outline", 10.0}, {"plain", 10.0}}));
  const auto h2 = heights(at_start("buildings.sumocfg", {"buildings.default_height_m=7", "buildings.level_height_m=3.5"}).network);
  EXPECT_EQ(h2, (std::map<std::string, double>{{"corner", 25.0}, {"levels", 14.0}, {"outline", 7.0}, {"plain", 7.0}}));
}

TEST(Buildings, TypesSelectWhichPolygonsOcclude) {
  const auto h = heights(at_start("buildings.sumocfg", {"buildings.types=building.yes, amenity.parking"}).network);
  EXPECT_EQ(h, (std::map<std::string, double>{{"corner", 25.0}, {"parking", 10.0}}));
  EXPECT_TRUE(at_start("buildings.sumocfg", {"buildings.types="}).network.buildings.empty());
  // Grass made an occluder by the filter hides the car as the building does.
  const std::vector<std::string> landuse = {"buildings.types=landuse"};
  const View v = south_sees_west(at_start("grass.sumocfg", landuse), config_of("grass.sumocfg", landuse));
  EXPECT_EQ(v.lidar_points, 0);
  EXPECT_EQ(v.link, radio::LinkState::kNlos);
}

TEST(Buildings, BadPolygonFilesAreInputErrorsNamingTheFileOrPolygon) {
  for (const auto& [cfg, expected] :
       {std::pair<std::string, std::string>{"bad_poly.sumocfg", "bad.poly.xml"},
        {"bad_height.sumocfg", "bad_height.sumocfg: polygon 'corner': height = 'tall': expected metres >= 0"}}) {
    auto sc = scenarios::sumocfg_scenario(kData + cfg, {"mode=single"});
    ASSERT_TRUE(sc) << sc.error().message;
    bool input_error = false;
    auto out = run_scenario(*sc, &input_error);
    ASSERT_FALSE(out) << cfg;
    EXPECT_TRUE(input_error) << cfg;
    EXPECT_NE(out.error().message.find(expected), std::string::npos) << out.error().message;
    EXPECT_EQ(out.error().message.find('\n'), std::string::npos) << out.error().message;
  }
  auto bad_list = scenarios::sumocfg_scenario(kData + "buildings.sumocfg", {"buildings.types=building,,landuse"});
  ASSERT_FALSE(bad_list);
  EXPECT_NE(bad_list.error().message.find("buildings.types = 'building,,landuse'"), std::string::npos) << bad_list.error().message;
}

}  // namespace
}  // namespace autocast::sim
