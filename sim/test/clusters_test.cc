// Distributed AutoCast's clustering stage (sim/clusters.h): grid cells and their alternating
// channels, the election rule, regions fixed where their leader was elected, hand-over, RSU domains
// first, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "sim/clusters.h"

namespace autocast::sim {
namespace {

ClusterVehicle at(int slot, double x, double y) { return {slot, VehicleId{100 + slot}, {x, y}}; }

const ClusterConfig kConfig{300.0, 1.79};  // R = 300 m: regions of radius 150 m + guard
const Time kT0 = Time::from_seconds(1.0);

ClusterStep step(ClusterState& s, const std::vector<ClusterVehicle>& v, Time now = kT0, std::vector<Eigen::Vector2d> rsus = {}) {
  return update_clusters(s, v, rsus, 151.79, kConfig, now);
}

const Region* region(const ClusterState& s, int id) {
  for (const Region& r : s.regions)
    if (r.id == id) return &r;
  return nullptr;
}

TEST(Clusters, CellsAndTheirChannelsFollowTheMapGrid) {
  EXPECT_EQ(cell_of({10, 20}, 300), (GridCell{0, 0}));
  EXPECT_EQ(cell_of({299.9, 300}, 300), (GridCell{0, 1}));
  EXPECT_EQ(cell_of({-0.1, -300.1}, 300), (GridCell{-1, -2}));
  EXPECT_EQ(channel_of({0, 0}), 0);
  EXPECT_EQ(channel_of({1, 0}), 1);
  EXPECT_EQ(channel_of({-1, 0}), 1);
  EXPECT_EQ(channel_of({-1, -1}), 0);
  EXPECT_TRUE(cell_center({1, -1}, 300).isApprox(Eigen::Vector2d(450, -150)));
}

TEST(Clusters, ThreeByThreeGridElectsOneLeaderPerCellOnAlternatingChannels) {
  ClusterState s;
  std::vector<ClusterVehicle> v;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v.push_back(at(i * 3 + j, 150 + 300 * i, 150 + 300 * j));
  const ClusterStep st = step(s, v);
  ASSERT_EQ(s.regions.size(), 9u);
  EXPECT_EQ(st.elected.size(), 9u);
  for (const Region& r : s.regions) {
    EXPECT_EQ(r.channel, (r.cell.i + r.cell.j) % 2) << r.cell.i << "," << r.cell.j;
    EXPECT_EQ(st.members(r.id), std::vector<int>{r.leader});  // 300 m apart: each alone
    // Every edge neighbour is on the other channel, every diagonal one on the same.
    for (const Region& o : s.regions) {
      const auto di = std::abs(o.cell.i - r.cell.i), dj = std::abs(o.cell.j - r.cell.j);
      if (di + dj == 1) {
        EXPECT_NE(o.channel, r.channel);
      }
      if (di == 1 && dj == 1) {
        EXPECT_EQ(o.channel, r.channel);
      }
    }
  }
}

TEST(Clusters, TheVehicleNearestTheCellCentreLeadsTiesGoToTheLowerSlot) {
  ClusterState s;
  // Cell (0,0), centre (150,150): slot 7 is 10 m off it, slot 2 is 40 m off, slot 4 is 20 m off.
  const ClusterStep st = step(s, {at(2, 110, 150), at(7, 150, 160), at(4, 170, 150)});
  ASSERT_EQ(s.regions.size(), 1u);
  EXPECT_EQ(s.regions[0].leader, 7);
  EXPECT_TRUE(s.regions[0].center.isApprox(Eigen::Vector2d(150, 160)));
  EXPECT_EQ(s.regions[0].elected, kT0);
  EXPECT_EQ(st.members(s.regions[0].id), (std::vector<int>{2, 4, 7}));

  ClusterState tie;
  step(tie, {at(9, 160, 150), at(3, 140, 150)});
  ASSERT_EQ(tie.regions.size(), 1u);
  EXPECT_EQ(tie.regions[0].leader, 3);
}

TEST(Clusters, RegionStaysWhereItsLeaderWasElectedAsTheLeaderMoves) {
  ClusterState s;
  step(s, {at(0, 150, 150), at(1, 200, 150)});
  ASSERT_EQ(s.regions.size(), 1u);
  const int id = s.regions[0].id;
  // The leader drives 120 m east, still inside its region: the centre does not follow.
  const ClusterStep st = step(s, {at(0, 270, 150), at(1, 20, 150)}, kT0 + Time::from_seconds(8));
  ASSERT_EQ(s.regions.size(), 1u);
  EXPECT_EQ(s.regions[0].id, id);
  EXPECT_TRUE(s.regions[0].center.isApprox(Eigen::Vector2d(150, 150)));
  EXPECT_EQ(s.regions[0].elected, kT0);
  EXPECT_TRUE(st.dissolved.empty());
  EXPECT_TRUE(st.elected.empty());
  EXPECT_EQ(st.members(id), (std::vector<int>{0, 1}));  // slot 1, 130 m from the centre, still in
}

TEST(Clusters, HandOverWhenTheLeaderLeavesItsRegionOrTheNetwork) {
  ClusterState s;
  step(s, {at(0, 150, 150), at(1, 100, 150), at(2, 160, 140)});
  ASSERT_EQ(s.regions.size(), 1u);
  ASSERT_EQ(s.regions[0].leader, 0);
  const Region old = s.regions[0];
  // The leader is 170 m from its centre (beyond 150 + 1.79): dissolved, and the cell elects again now.
  const Time t1 = kT0 + Time::from_seconds(10);
  ClusterStep st = step(s, {at(0, 320, 150), at(1, 100, 150), at(2, 160, 140)}, t1);
  ASSERT_EQ(st.dissolved.size(), 1u);
  EXPECT_EQ(st.dissolved[0], old);
  // Cell (0,0) elects slot 2 (14 m off its centre); slot 0, 160 m from that, elects in cell (1,0).
  ASSERT_EQ(s.regions.size(), 2u);
  EXPECT_EQ(st.elected.size(), 2u);
  const Region* home = nullptr;
  for (const Region& r : s.regions)
    if (r.cell == GridCell{0, 0}) home = &r;
  ASSERT_NE(home, nullptr);
  EXPECT_EQ(home->leader, 2);
  EXPECT_GT(home->id, old.id);
  EXPECT_EQ(home->elected, t1);
  EXPECT_TRUE(home->center.isApprox(Eigen::Vector2d(160, 140)));
  EXPECT_EQ(st.region_of.at(1), home->id);

  // The new leader leaves the network: its region goes, slot 1 leads the cell.
  const int home_id = home->id;
  st = step(s, {at(0, 320, 150), at(1, 100, 150)}, t1 + Time::from_ms(100));
  ASSERT_EQ(st.dissolved.size(), 1u);
  EXPECT_EQ(st.dissolved[0].id, home_id);
  EXPECT_EQ(region(s, home_id), nullptr);
  ASSERT_EQ(st.elected.size(), 1u);
  EXPECT_EQ(region(s, st.elected[0])->leader, 1);

  // Its slot taken by another vehicle is not the leader either.
  const int lead = st.elected[0];
  st = step(s, {at(0, 320, 150), {1, VehicleId{999}, {100, 150}}}, t1 + Time::from_ms(200));
  ASSERT_EQ(st.dissolved.size(), 1u);
  EXPECT_EQ(st.dissolved[0].id, lead);
}

TEST(Clusters, RsuDomainsComeFirstAndALeaderEnteringOneHandsOver) {
  ClusterState s;
  const std::vector<Eigen::Vector2d> rsu{{600, 150}};
  // Slot 1 is 100 m from the RSU: the RSU's, in no region.
  ClusterStep st = step(s, {at(0, 150, 150), at(1, 500, 150)}, kT0, rsu);
  ASSERT_EQ(s.regions.size(), 1u);
  EXPECT_FALSE(st.region_of.contains(1));
  EXPECT_EQ(st.region_of.at(0), s.regions[0].id);
  // The leader drives into the RSU's domain (still within its region's reach): hand-over to the RSU.
  st = step(s, {at(0, 290, 150), at(1, 500, 150)}, kT0 + Time::from_seconds(1), {{420, 150}});
  EXPECT_EQ(st.dissolved.size(), 1u);
  EXPECT_TRUE(s.regions.empty());
  EXPECT_TRUE(st.region_of.empty());
}

TEST(Clusters, OneRegionPerCellAndVehiclesJoinTheNearestCentre) {
  ClusterState s;
  // Two vehicles 280 m apart in one cell: the region around the more central one cannot reach the
  // other, which stays uncovered (its cell already has a region) ...
  ClusterStep st = step(s, {at(0, 150, 150), at(1, 5, 5)});
  ASSERT_EQ(s.regions.size(), 1u);
  EXPECT_FALSE(st.region_of.contains(1));
  // ... and a vehicle within reach of two regions joins the nearer centre.
  st = step(s, {at(0, 150, 150), at(1, 5, 5), at(2, 450, 150), at(3, 320, 150)});
  ASSERT_EQ(s.regions.size(), 2u);
  EXPECT_EQ(st.region_of.at(3), st.region_of.at(2));  // 130 m from slot 2's centre, 170 m from slot 0's
  EXPECT_NE(st.region_of.at(2), st.region_of.at(0));
}

TEST(Clusters, ResultDoesNotDependOnInputOrder) {
  std::vector<ClusterVehicle> v;
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-700, 700);
  for (int k = 0; k < 40; ++k) v.push_back(at(k, u(gen), u(gen)));
  ClusterState a, b;
  std::vector<ClusterVehicle> shuffled = v;
  for (int round = 0; round < 5; ++round) {
    for (auto& x : v) x.position += Eigen::Vector2d(30, -12);
    shuffled = v;
    std::shuffle(shuffled.begin(), shuffled.end(), gen);
    const ClusterStep sa = step(a, v, kT0 + Time::from_seconds(round));
    const ClusterStep sb = step(b, shuffled, kT0 + Time::from_seconds(round));
    EXPECT_EQ(sa.region_of, sb.region_of);
    EXPECT_EQ(sa.elected, sb.elected);
    EXPECT_EQ(a.regions, b.regions);
    EXPECT_GE(a.regions.size(), 4u);
  }
}

}  // namespace
}  // namespace autocast::sim
