// Path loss equals values computed by hand (python, from the channel.md formulas) within 0.01 dB, at
// six distances per model and state; link state from geometry (fake LineOfSightQuery) and from the
// TR 37.885 probabilities.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "radio_models/link_state.h"
#include "radio_models/pathloss.h"

namespace autocast::radio {
namespace {

constexpr double kTolDb = 0.01;
constexpr double kDistances[] = {10, 50, 100, 300, 500, 1000};

struct Case {
  PathLossModel model;
  LinkState state;
  double env_height_m;  // B1 environment height
  double expected_db[6];
};

// Median loss at 5.9 GHz, antennas 1.5 m, car blocker 1.6 m (mu_a = 9 + max(0, 15 log10 d - 41)).
const Case kCases[] = {
    {PathLossModel::kTr37885Highway, LinkState::kLos, 1.0, {67.8170, 81.7964, 87.8170, 97.3595, 101.7964, 107.8170}},
    {PathLossModel::kTr37885Highway, LinkState::kNlosv, 1.0, {76.8170, 90.7964, 96.8170, 106.3595, 110.7964, 120.8170}},
    {PathLossModel::kTr37885Highway, LinkState::kNlos, 1.0, {81.4191, 102.3882, 111.4191, 125.7327, 132.3882, 141.4191}},
    {PathLossModel::kTr37885Urban, LinkState::kLos, 1.0, {69.4995, 81.1723, 86.1995, 94.1674, 97.8723, 102.8995}},
    {PathLossModel::kTr37885Urban, LinkState::kNlosv, 1.0, {78.4995, 90.1723, 95.1995, 103.1674, 106.8723, 115.8995}},
    {PathLossModel::kTr37885Urban, LinkState::kNlos, 1.0, {81.4191, 102.3882, 111.4191, 125.7327, 132.3882, 141.4191}},
    {PathLossModel::kFreeSpace, LinkState::kLos, 1.0, {67.8648, 81.8442, 87.8648, 97.4072, 101.8442, 107.8648}},
    {PathLossModel::kFreeSpace, LinkState::kNlosv, 1.0, {76.8648, 90.8442, 96.8648, 106.4072, 110.8442, 120.8648}},
    {PathLossModel::kTr36885B1, LinkState::kLos, 1.0, {65.1170, 88.0157, 100.0569, 119.1418, 128.0157, 140.0569}},
    {PathLossModel::kTr36885B1, LinkState::kLos, 0.0, {65.1170, 80.9837, 87.8170, 102.6334, 111.5073, 123.5485}},
    {PathLossModel::kTr36885B1, LinkState::kNlosv, 1.0, {74.1170, 97.0157, 109.0569, 128.1418, 137.0157, 153.0569}},
    {PathLossModel::kTr36885B1, LinkState::kNlos, 1.0, {62.5335, 99.6407, 119.6607, 149.3098, 160.8418, 174.2893}},
};

class PathLossTable : public ::testing::TestWithParam<Case> {};

TEST_P(PathLossTable, MatchesHandComputedValues) {
  const Case& c = GetParam();
  PathLossParams p;
  p.b1_environment_height_m = c.env_height_m;
  for (int i = 0; i < 6; ++i) {
    auto pl = median_pathloss_db(c.model, c.state, kDistances[i], p);
    ASSERT_TRUE(pl.ok()) << pl.error().message;
    EXPECT_NEAR(*pl, c.expected_db[i], kTolDb) << pathloss_model_name(c.model) << " " << link_state_name(c.state)
                                               << " d=" << kDistances[i];
  }
}
INSTANTIATE_TEST_SUITE_P(AllModels, PathLossTable, ::testing::ValuesIn(kCases));

TEST(PathLoss, B1BreakpointAndChannelMdFigures) {
  PathLossParams p;  // h' = 0.5
  EXPECT_NEAR(b1_breakpoint_m(p), 19.667, 0.001);
  p.b1_environment_height_m = 0.0;  // h' = 1.5 -> 177 m at 5.9 GHz
  EXPECT_NEAR(b1_breakpoint_m(p), 177.0, 0.001);
  // channel.md §1a: 102.6 dB (h'=1.5) and 119.1 dB (h'=0.5) at 300 m.
  EXPECT_NEAR(b1_los_db(300, p), 102.6, 0.05);
  p.b1_environment_height_m = 1.0;
  EXPECT_NEAR(b1_los_db(300, p), 119.1, 0.05);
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
