// Path loss equals values computed by hand (python, from the channel.md formulas) within 0.01 dB, at
// six distances per model and state; link state from geometry (fake LineOfSightQuery) and from the
// TR 37.885 probabilities.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "radio_models/link_state.h"
#include "radio_models/pathloss.h"
#include "radio_models/pathloss_reference.h"

namespace autocast::radio {
namespace {

constexpr double kTolDb = kPathLossReferenceTolDb;

class PathLossTable : public ::testing::TestWithParam<PathLossReferenceCase> {};

TEST_P(PathLossTable, MatchesHandComputedValues) {
  const PathLossReferenceCase& c = GetParam();
  PathLossParams p;
  p.b1_environment_height_m = c.env_height_m;
  for (std::size_t i = 0; i < kPathLossReferenceDistances.size(); ++i) {
    const double d = kPathLossReferenceDistances[i];
    auto pl = median_pathloss_db(c.model, c.state, d, p);
    ASSERT_TRUE(pl.ok()) << pl.error().message;
    EXPECT_NEAR(*pl, c.expected_db[i], kTolDb) << pathloss_model_name(c.model) << " " << link_state_name(c.state)
                                               << " d=" << d;
  }
}
INSTANTIATE_TEST_SUITE_P(AllModels, PathLossTable, ::testing::ValuesIn(pathloss_reference_cases()));

TEST(PathLoss, B1BreakpointAndChannelMdFigures) {
  PathLossParams p;  // h' = 0.5
  EXPECT_NEAR(b1_breakpoint_m(p), 19.667, 0.001);
  p.b1_environment_height_m = 0.0;  // h' = 1.5 -> 177 m at 5.9 GHz
  EXPECT_NEAR(b1_breakpoint_m(p), 177.0, 0.001);
  // channel.md §1a: 102.6 dB (h'=1.5) and 119.1 dB (h'=0.5) at 300 m.
  for (const B1Figure& f : b1_channel_md_figures()) {
    p.b1_environment_height_m = f.env_height_m;
    EXPECT_NEAR(b1_los_db(f.d_m, p), f.expected_db, kB1FigureTolDb) << f.env_height_m;
  }
  p.b1_environment_height_m = 1.0;
  // Below the 3 m minimum the distance is clipped.
  EXPECT_DOUBLE_EQ(b1_los_db(1.0, p), b1_los_db(3.0, p));
}

TEST(PathLoss, B1NlosIsSymmetricInTheTwoStreets) {
  PathLossParams p;
  EXPECT_NEAR(b1_nlos_db(200, 30, p), 127.4264, kTolDb);
  EXPECT_NEAR(b1_nlos_db(30, 200, p), 127.4264, kTolDb);
  EXPECT_NEAR(b1_nlos_db(100, 50, p), 127.7283, kTolDb);
}

TEST(PathLoss, BlockerLossCases) {
  // TR 37.885 §6.2.1: both antennas above the blocker -> 0; both below -> mu 9 dB / 4.5; else 5 / 4.
  EXPECT_EQ(tr37885_blocker_loss(100, 2.0, 2.0, 1.6), (BlockerLoss{0.0, 0.0}));
  EXPECT_EQ(tr37885_blocker_loss(100, 1.5, 1.5, 1.6), (BlockerLoss{9.0, 4.5}));
  EXPECT_EQ(tr37885_blocker_loss(100, 1.5, 2.0, 1.6), (BlockerLoss{5.0, 4.0}));
  EXPECT_NEAR(tr37885_blocker_loss(1000, 1.5, 1.5, 3.0).mean_db, 9.0 + 45.0 - 41.0, 1e-9);
  // Clipped at 0: a very negative draw gives no loss.
  EXPECT_DOUBLE_EQ(blocker_loss_from_normal_db({9.0, 4.5}, -3.0), 0.0);
  EXPECT_DOUBLE_EQ(blocker_loss_from_normal_db({9.0, 4.5}, 1.0), 13.5);
}

TEST(PathLoss, BadInputIsAnError) {
  PathLossParams p;
  EXPECT_FALSE(median_pathloss_db(PathLossModel::kTr37885Highway, LinkState::kLos, -5.0, p).ok());
  EXPECT_FALSE(median_pathloss_db(PathLossModel::kTr37885Highway, LinkState::kLos, 0.0, p).ok());
  EXPECT_FALSE(median_pathloss_db(PathLossModel::kFreeSpace, LinkState::kNlos, 100.0, p).ok());
  p.freq_ghz = 0.0;
  EXPECT_FALSE(median_pathloss_db(PathLossModel::kTr37885Urban, LinkState::kLos, 100.0, p).ok());
  EXPECT_FALSE(parse_pathloss_model("winner").ok());
  EXPECT_FALSE(parse_link_state("blocked").ok());
  EXPECT_EQ(*parse_pathloss_model("tr36885-b1"), PathLossModel::kTr36885B1);
  EXPECT_EQ(*parse_link_state("nlosv"), LinkState::kNlosv);
}

// A fake scene: a truck sits between x = 40 and 60 m, a building beyond x = 500 m.
class FakeScene : public LineOfSightQuery {
 public:
  LineOfSight query(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const override {
    const double lo = std::min(a.x(), b.x()), hi = std::max(a.x(), b.x());
    if (hi > 500.0) return {LinkObstruction::kBuilding, 0.0, 0};
    if (lo < 40.0 && hi > 60.0) return {LinkObstruction::kVehicle, 3.0, 1};
    return {};
  }
};

TEST(LinkState, FromGeometry) {
  FakeScene s;
  const Eigen::Vector3d a(0, 0, 1.5);
  EXPECT_EQ(query_link_geometry(s, a, {30, 0, 1.5}), (LinkGeometry{LinkState::kLos, 0.0}));
  EXPECT_EQ(query_link_geometry(s, a, {100, 0, 1.5}), (LinkGeometry{LinkState::kNlosv, 3.0}));
  EXPECT_EQ(query_link_geometry(s, a, {600, 0, 1.5}), (LinkGeometry{LinkState::kNlos, 0.0}));
}

TEST(LinkState, Tr37885Probabilities) {
  struct P { LosEnvironment env; VehicleDensity dens; double d; double los; };
  // Hand-computed: highway medium at 300 m: 2.7e-6*9e4 - 0.75 + 1 = 0.493; urban low at 100 m: 0.8548 e^-0.64.
  const P cases[] = {{LosEnvironment::kHighway, VehicleDensity::kMedium, 300, 0.493},
                     {LosEnvironment::kHighway, VehicleDensity::kLow, 100, 1.5e-6 * 1e4 - 0.15 + 1.0},
                     {LosEnvironment::kHighway, VehicleDensity::kHigh, 10, 3.2e-6 * 100 - 0.03 + 1.0},
                     // Beyond the vertex (0.0025 / 5.4e-6 = 462.96 m) P_LOS is held at its minimum 0.42130.
                     {LosEnvironment::kHighway, VehicleDensity::kMedium, 800, 1.0 - 0.0025 * 0.0025 / (4 * 2.7e-6)},
                     {LosEnvironment::kUrban, VehicleDensity::kLow, 100, 0.8548 * std::exp(-0.64)},
                     {LosEnvironment::kUrban, VehicleDensity::kHigh, 50, 0.8962 * std::exp(-0.85)}};
  for (const auto& c : cases) {
    const auto p = tr37885_state_probabilities(c.env, c.dens, c.d);
    EXPECT_NEAR(p.los, c.los, 1e-9);
    EXPECT_NEAR(p.los + p.nlosv + p.nlos, 1.0, 1e-12);
    EXPECT_GE(p.nlosv, 0.0);
    EXPECT_GE(p.nlos, 0.0);
  }
  const auto p = tr37885_state_probabilities(LosEnvironment::kHighway, VehicleDensity::kMedium, 300);
  EXPECT_EQ(state_from_uniform(p, 0.1), LinkState::kLos);
  EXPECT_EQ(state_from_uniform(p, p.los + 0.5 * p.nlosv), LinkState::kNlosv);
  EXPECT_EQ(state_from_uniform(p, 0.99999), LinkState::kNlos);
}

}  // namespace
}  // namespace autocast::radio
