// RSUs where the map says and distributed AutoCast where there is none (issue 14, item 3), on
// sim/test/data/junction: a signalised four-arm junction C at (150, 150), arms 150 m, flows from
// every arm.
#include <gtest/gtest.h>

#include <cstdlib>
#include <set>

#include "scenarios/scenario.h"
#include "sim/run.h"

namespace autocast::sim {
namespace {

const std::string kCfg = std::string(AUTOCAST_SOURCE_DIR) + "/sim/test/data/junction/junction.sumocfg";

RunOutput run_with(std::vector<std::string> extra, const std::string& timeout = "20") {
  std::vector<std::string> sets = {"mode=autocast", "penetration=1.0", "seed=1", "timeout_s=" + timeout, "lidar.model=VLP-16"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  auto sc = scenarios::sumocfg_scenario(kCfg, sets);
  EXPECT_TRUE(sc) << sc.error().message;
  auto out = run_scenario(*sc);
  EXPECT_TRUE(out) << out.error().message;
  return std::move(*out);
}

// Without RSUs every equipped vehicle runs distributed AutoCast. With R = 150 m the junction is the
// corner of four cells: leaders on both channels schedule their regions and deliver.
TEST(Distributed, WithoutRsusLeadersScheduleTheirRegionsAndDeliver) {
  const RunOutput out = run_with({"rsu=none", "cluster.cell_m=150"});
  EXPECT_TRUE(out.rsus.empty());
  ASSERT_GE(out.regions.size(), 2u);
  std::set<std::string> delivering_leaders;
  std::set<int> channels;
  long long delivered = 0;
  for (const RegionRecord& r : out.regions) {
    EXPECT_EQ(r.channel, ((r.cell.i + r.cell.j) % 2 + 2) % 2);
    // The centre is where the leader stood when elected: inside the region's cell.
    EXPECT_GE(r.x_m, 150.0 * static_cast<double>(r.cell.i));
    EXPECT_LT(r.x_m, 150.0 * static_cast<double>(r.cell.i + 1));
    EXPECT_LE(r.delivered, r.scheduled);
    if (r.dissolved_s) {
      EXPECT_GT(*r.dissolved_s, r.elected_s);
    }
    if (r.delivered > 0) delivering_leaders.insert(r.leader);
    channels.insert(r.channel);
    delivered += r.delivered;
  }
  std::printf("%zu regions, %zu leaders delivered, %lld deliveries, %zu delivery rows\n", out.regions.size(), delivering_leaders.size(),
              delivered, out.deliveries.size());
  EXPECT_GE(delivering_leaders.size(), 2u);
  EXPECT_EQ(channels, (std::set<int>{0, 1}));
  long long rows_delivered = 0;
  for (const auto& d : out.deliveries) rows_delivered += d.delivered ? 1 : 0;
  EXPECT_EQ(rows_delivered, delivered);  // every delivery came from a region's schedule
  ASSERT_TRUE(out.result.awareness_ratio);
  EXPECT_GT(out.result.awareness_ratio->combined, out.result.awareness_ratio->own);
}

// Same configuration, same regions and rows (elections, hearing and schedule draws are seeded).
TEST(Distributed, SameConfigSameRegionsAndRows) {
  const RunOutput a = run_with({"rsu=none", "cluster.cell_m=150"}, "6");
  const RunOutput b = run_with({"rsu=none", "cluster.cell_m=150"}, "6");
  ASSERT_FALSE(a.regions.empty());
  EXPECT_EQ(a.regions, b.regions);
  EXPECT_EQ(a.deliveries, b.deliveries);
  EXPECT_EQ(a.schedules, b.schedules);
}

// rsu = C puts the RSU where rsu = auto does (the one traffic light), and the run is the same.
TEST(Distributed, JunctionIdPlacesTheRsuThereAsAutoDoes) {
  const RunOutput automatic = run_with({}, "6");
  const RunOutput listed = run_with({"rsu=C"}, "6");
  ASSERT_EQ(automatic.rsus.size(), 1u);
  ASSERT_EQ(listed.rsus.size(), 1u);
  EXPECT_EQ(listed.rsus[0], automatic.rsus[0]);
  EXPECT_NEAR(listed.rsus[0].x_m, 150.0, 0.01);
  EXPECT_NEAR(listed.rsus[0].y_m, 150.0, 0.01);
  EXPECT_TRUE(listed.regions.empty());  // every arm is within the RSU's 150 m domain
  EXPECT_FALSE(listed.deliveries.empty());
  EXPECT_EQ(listed.deliveries, automatic.deliveries);
}

// A coordinate list places two RSUs; the vehicles beyond both domains form regions.
TEST(Distributed, CoordinateListPlacesTwoRsus) {
  const RunOutput out = run_with({"rsu=150,10;150,290", "radio.domain_radius_m=60"}, "10");
  ASSERT_EQ(out.rsus.size(), 2u);
  EXPECT_DOUBLE_EQ(out.rsus[0].x_m, 150.0);
  EXPECT_DOUBLE_EQ(out.rsus[0].y_m, 10.0);
  EXPECT_DOUBLE_EQ(out.rsus[1].y_m, 290.0);
  // The east-west arms are more than 60 m from both RSUs: distributed AutoCast serves them.
  EXPECT_FALSE(out.regions.empty());
}

// Distributed AutoCast on a motorway (sim/test/data/highway: 2 km straight, two lanes each way, no
// junction, 1800 veh/h each way at 33 m/s): no RSU anywhere. Leaders are elected cell after cell along
// the road; neighbouring cells alive at the same time are on different channels; leaders drive out
// of their regions at motorway speed, so regions dissolve and their cells elect again (hand-over).
TEST(Distributed, HighwayLeadersAlongTheRoadOnAlternatingChannels) {
  const std::string cfg = std::string(AUTOCAST_SOURCE_DIR) + "/sim/test/data/highway/highway.sumocfg";
  auto sc = scenarios::sumocfg_scenario(cfg, {"mode=autocast", "rsu=none", "seed=1", "timeout_s=40", "lidar.model=VLP-16"});
  ASSERT_TRUE(sc) << sc.error().message;
  auto out = run_scenario(*sc);
  ASSERT_TRUE(out) << out.error().message;
  EXPECT_TRUE(out->rsus.empty());
  std::set<std::int64_t> columns;
  std::set<std::string> delivering;
  int neighbours_alive_together = 0, reelected = 0;
  for (const RegionRecord& a : out->regions) {
    EXPECT_EQ(a.channel, ((a.cell.i + a.cell.j) % 2 + 2) % 2);
    columns.insert(a.cell.i);
    if (a.delivered > 0) delivering.insert(a.leader);
    const double a_end = a.dissolved_s.value_or(1e9);
    for (const RegionRecord& b : out->regions) {
      if (b.id <= a.id) continue;
      const bool overlap = b.elected_s < a_end && a.elected_s < b.dissolved_s.value_or(1e9);
      if (overlap && std::abs(a.cell.i - b.cell.i) + std::abs(a.cell.j - b.cell.j) == 1) {
        ++neighbours_alive_together;
        EXPECT_NE(a.channel, b.channel) << "regions " << a.id << " and " << b.id;
      }
      if (a.dissolved_s && b.cell == a.cell && b.elected_s >= *a.dissolved_s) ++reelected;
    }
  }
  std::printf("%zu regions in %zu cell columns, %zu leaders delivered, %d neighbour pairs alive together, %d re-elections\n",
              out->regions.size(), columns.size(), delivering.size(), neighbours_alive_together, reelected);
  EXPECT_GE(columns.size(), 5u);  // 2 km of 300 m cells: leaders along the whole road
  EXPECT_GE(delivering.size(), 2u);
  EXPECT_GT(neighbours_alive_together, 0);
  EXPECT_GT(reelected, 0);
}

}  // namespace
}  // namespace autocast::sim
