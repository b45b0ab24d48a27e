// The distributed-regions stage (sim/distributed.h) with a fake scheduler behind sim/domains.h: which
// regions are elected, who is in each, that co-channel regions go on air together, and the run's
// log of regions. No SUMO, no scene, no radio.
#include "sim/distributed.h"

#include <gtest/gtest.h>

#include "sim/test/stage_fixtures.h"

namespace autocast::sim {
namespace {

using testing::actor_fleet;
using testing::slot;
using testing::update;
using testing::vehicle;
using testing::world_of;

// Records what the stage asks for; every domain is "scheduled" with one pair per member and one
// delivery per transmission.
struct FakeScheduler final : DomainScheduler {
  std::vector<std::vector<SensorSlot>> planned;       // each plan's domain
  std::vector<std::vector<std::size_t>> on_air;       // each transmit_together: its domains' sizes
  std::vector<std::uint64_t> seeds;
  double control_chance(SensorSlot, RadioNode) const override { return 1.0; }
  double chance(SensorSlot, SensorSlot) const override { return 1.0; }
  Expected<std::optional<PlannedDomain>> plan_domain(Time, DomainProblem dp, RadioNode, std::optional<SensorSlot> own, std::uint64_t seed,
                                              RngStream&) override {
    EXPECT_TRUE(own.has_value());  // the leader always has its own schedule
    planned.push_back(dp.domain);
    seeds.push_back(seed);
    PlannedDomain p;
    p.scheduled = static_cast<long long>(dp.domain.size());
    p.dp = std::move(dp);
    return std::optional<PlannedDomain>(std::move(p));
  }
  Expected<std::vector<std::vector<Reception>>> transmit_together(const std::vector<const PlannedDomain*>& domains) override {
    std::vector<std::size_t> sizes;
    for (const PlannedDomain* d : domains) sizes.push_back(d->dp.domain.size());
    on_air.push_back(sizes);
    return std::vector<std::vector<Reception>>(domains.size());
  }
  long long deliver(Time, const PlannedDomain&, const std::vector<Reception>&, std::uint64_t) override { return 1; }
};

DistributedConfig config() {
  DistributedConfig c;
  c.cluster = ClusterConfig{100.0, 2.0};  // 100 m cells, regions of radius 52 m
  c.rsu_reach_m = 52.0;
  c.seed = 5;
  return c;
}

const RegionRecord* led_by(const DistributedRegions& d, const std::string& leader, bool alive = true) {
  for (const RegionRecord& r : d.log())
    if (r.leader == leader && r.dissolved_s.has_value() != alive) return &r;
  return nullptr;
}

// Slots 0 and 2 in cell (0, 0) (channel 0), slot 1 in (1, 0) (channel 1), slot 3 in (1, 1) (channel 0).
TEST(DistributedRegions, LeadersScheduleTheirRegionsAndCoChannelRegionsGoOnAirTogether) {
  Fleet fleet = actor_fleet(4);
  update(fleet, world_of(Time::from_ms(100), {vehicle(0, Role::kOccluder, 50, 50), vehicle(1, Role::kOccluder, 150, 50),
                                              vehicle(2, Role::kOccluder, 60, 40), vehicle(3, Role::kOccluder, 150, 150)}));
  DistributedRegions d(config());
  FakeScheduler fake;
  ASSERT_TRUE(d.interval(Time::from_ms(100), fleet, {}, {}, fake).ok());
  ASSERT_EQ(d.log().size(), 3u);
  const RegionRecord* r0 = led_by(d, fleet[slot(0)].name);
  const RegionRecord* r1 = led_by(d, fleet[slot(1)].name);
  const RegionRecord* r3 = led_by(d, fleet[slot(3)].name);
  ASSERT_TRUE(r0 && r1 && r3);
  EXPECT_EQ(r0->channel, 0);
  EXPECT_EQ(r1->channel, 1);
  EXPECT_EQ(r3->channel, 0);
  EXPECT_EQ(r0->scheduled, 2);  // leader and slot 2
  EXPECT_EQ(r1->scheduled, 1);
  EXPECT_EQ(r0->delivered, 1);
  EXPECT_DOUBLE_EQ(r0->elected_s, 0.1);
  EXPECT_FALSE(r0->dissolved_s);
  // One plan per region, by id; channel 0's two regions on air together, then channel 1's one.
  ASSERT_EQ(fake.planned.size(), 3u);
  EXPECT_EQ(fake.on_air, (std::vector<std::vector<std::size_t>>{{2, 1}, {1}}));
  // The leaders' scheduler streams differ by region.
  EXPECT_NE(fake.seeds[0], fake.seeds[1]);

  // Slot 0 leaves its region: it is dissolved, and slot 2 leads cell (0, 0) from now on.
  update(fleet, world_of(Time::from_ms(200), {vehicle(0, Role::kOccluder, 250, 250), vehicle(1, Role::kOccluder, 150, 50),
                                              vehicle(2, Role::kOccluder, 60, 40), vehicle(3, Role::kOccluder, 150, 150)}));
  ASSERT_TRUE(d.interval(Time::from_ms(200), fleet, {}, {}, fake).ok());
  const RegionRecord* gone = led_by(d, fleet[slot(0)].name, /*alive=*/false);
  ASSERT_TRUE(gone);
  EXPECT_DOUBLE_EQ(*gone->dissolved_s, 0.2);
  ASSERT_TRUE(led_by(d, fleet[slot(2)].name));
  EXPECT_EQ(d.state().clusters.regions.size(), 4u);  // 1 and 3 go on; 2 in (0, 0) and 0 in (2, 2) elected
}

// A vehicle within an RSU's reach is the RSU's: it neither leads nor joins a region.
TEST(DistributedRegions, VehiclesNearAnRsuStayOutOfRegions) {
  Fleet fleet = actor_fleet(2);
  update(fleet, world_of(Time::from_ms(100), {vehicle(0, Role::kOccluder, 50, 50), vehicle(1, Role::kOccluder, 350, 50)}));
  DistributedRegions d(config());
  FakeScheduler fake;
  ASSERT_TRUE(d.interval(Time::from_ms(100), fleet, {}, {Eigen::Vector2d(60, 60)}, fake).ok());
  ASSERT_EQ(d.log().size(), 1u);
  EXPECT_EQ(d.log()[0].leader, fleet[slot(1)].name);
  ASSERT_EQ(fake.planned.size(), 1u);
  EXPECT_EQ(fake.planned[0], (std::vector<SensorSlot>{slot(1)}));
}

}  // namespace
}  // namespace autocast::sim
