// Geo-referenced export: the committed UTM test network's convBoundary corners map to its
// origBoundary longitudes / latitudes (netconvert wrote both from the same nodes), and a run
// becomes valid GeoJSON.
#include "results/geojson.h"

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenarios/sumo_files.h"

namespace autocast::results {
namespace {

const std::string kNet = std::string(AUTOCAST_SOURCE_DIR) + "/results/test/data/geo/geo.net.xml";

// Metres between two WGS84 points close together (equirectangular, mean Earth radius 6371008.8 m,
// IUGG): plenty for a 1 m check over a few hundred metres.
double metres(const LonLat& a, double lon, double lat) {
  const double rad = M_PI / 180.0, r = 6371008.8;
  const double dx = (a.lon_deg - lon) * rad * std::cos(lat * rad) * r, dy = (a.lat_deg - lat) * rad * r;
  return std::hypot(dx, dy);
}

GeoReference reference_of(const scenarios::NetLocation& loc) { return {loc.proj, loc.offset_x_m, loc.offset_y_m}; }

TEST(GeoJson, ConvBoundaryCornersMapToOrigBoundaryWithinOneMetre) {
  auto loc = scenarios::read_net_location(kNet);
  ASSERT_TRUE(loc) << loc.error().message;
  ASSERT_NE(loc->proj.find("+proj=utm"), std::string::npos);
  const GeoReference geo = reference_of(*loc);
  for (int corner = 0; corner < 2; ++corner) {
    auto p = to_wgs84(geo, loc->conv[2 * corner], loc->conv[2 * corner + 1]);
    ASSERT_TRUE(p) << p.error().message;
    EXPECT_LT(metres(*p, loc->orig[2 * corner], loc->orig[2 * corner + 1]), 1.0)
        << "corner " << corner << ": " << p->lon_deg << ", " << p->lat_deg;
  }
  // A wrong zone moves the answer by hundreds of kilometres: the check above can fail.
  GeoReference wrong = geo;
  wrong.proj = "+proj=utm +zone=33 +ellps=WGS84 +datum=WGS84 +units=m +no_defs";
  auto q = to_wgs84(wrong, loc->conv[0], loc->conv[1]);
  ASSERT_TRUE(q);
  EXPECT_GT(metres(*q, loc->orig[0], loc->orig[1]), 100e3);
}

TEST(GeoJson, NetworkWithoutGeoReferenceIsOneClearError) {
  auto p = to_wgs84(GeoReference{"!", 150, 150}, 0, 0);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("no geo reference"), std::string::npos) << p.error().message;
  auto lcc = to_wgs84(GeoReference{"+proj=lcc +lat_1=45", 0, 0}, 0, 0);
  ASSERT_FALSE(lcc);
  EXPECT_NE(lcc.error().message.find("only UTM"), std::string::npos) << lcc.error().message;
}

TEST(GeoJson, TrajectoriesAreLineStringsWithTimesAndRsusArePoints) {
  auto loc = scenarios::read_net_location(kNet);
  ASSERT_TRUE(loc);
  GeoRun run;
  run.run.run_id = "r1";
  run.result = RunResult{};
  run.result->outcome = Outcome::kIncomplete;
  run.series = {{0.0, "a", 10, 10, 0, 5}, {0.0, "b", 50, 50, 0, 5}, {0.1, "a", 10.5, 10, 0, 5}, {0.2, "a", 11, 10, 0, 5}};
  run.extras.equipped = {"a"};
  run.extras.rsus = {{"rsu_0", 200, 200}};
  run.extras.geo = reference_of(*loc);
  auto text = geojson(run);
  ASSERT_TRUE(text) << text.error().message;
  const auto j = nlohmann::json::parse(*text);
  EXPECT_EQ(j["type"], "FeatureCollection");
  ASSERT_EQ(j["features"].size(), 3u);
  const auto& a = j["features"][0];
  EXPECT_EQ(a["geometry"]["type"], "LineString");
  ASSERT_EQ(a["geometry"]["coordinates"].size(), 3u);
  EXPECT_EQ(a["properties"]["times_s"], nlohmann::json::array({0.0, 0.1, 0.2}));
  EXPECT_EQ(a["properties"]["equipped"], true);
  EXPECT_EQ(a["properties"]["outcome"], "incomplete");
  const double lon = a["geometry"]["coordinates"][0][0], lat = a["geometry"]["coordinates"][0][1];
  EXPECT_NEAR(lon, 11.5701, 0.001);  // 10 m north-east of the south-west node
  EXPECT_NEAR(lat, 48.1401, 0.001);
  EXPECT_EQ(j["features"][1]["geometry"]["type"], "Point");  // seen once
  EXPECT_EQ(j["features"][1]["properties"]["equipped"], false);
  EXPECT_EQ(j["features"][2]["properties"]["role"], "rsu");
  run.extras.geo->proj = "!";
  EXPECT_FALSE(geojson(run));
}

TEST(GeoJson, DeliveredSharedObjectsArePointsWhereTheSenderSawThem) {
  auto loc = scenarios::read_net_location(kNet);
  ASSERT_TRUE(loc);
  GeoRun run;
  run.run.run_id = "r1";
  run.extras.geo = reference_of(*loc);
  DeliveryRow got{0.3, "a", "b", 7, 2400, true, 12.5, 10.0, 10.0};
  DeliveryRow lost{0.3, "a", "c", 7, 2400, false, std::nullopt, 10.0, 10.0};
  DeliveryRow old{0.4, "a", "b", 8, 2400, true, 20.0, std::nullopt, std::nullopt};  // stored before positions were
  run.deliveries = {got, lost, old};
  auto text = geojson(run);
  ASSERT_TRUE(text) << text.error().message;
  const auto j = nlohmann::json::parse(*text);
  ASSERT_EQ(j["features"].size(), 1u);
  const auto& f = j["features"][0];
  EXPECT_EQ(f["geometry"]["type"], "Point");
  EXPECT_EQ(f["properties"]["role"], "shared_object");
  EXPECT_EQ(f["properties"]["receiver"], "b");
  EXPECT_EQ(f["properties"]["latency_ms"], 12.5);
  EXPECT_NEAR(f["geometry"]["coordinates"][0].get<double>(), 11.5701, 0.001);  // as the trajectory test's (10, 10)
  EXPECT_NEAR(f["geometry"]["coordinates"][1].get<double>(), 48.1401, 0.001);
}

}  // namespace
}  // namespace autocast::results
