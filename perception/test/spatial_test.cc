#include "perception/spatial.h"

#include <cmath>

#include <gtest/gtest.h>

#include "perception/synthetic.h"
#include "perception/test/test_util.h"
#include "perception/truth.h"
#include "sim/core/rng.h"

namespace autocast::perception {
namespace {

KnownBox kb(double x, double y, double L, double W, double h = 0.0, double top = 1.5) {
  return KnownBox{OrientedBox2{{x, y}, L, W, h}, top};
}

TEST(Spatial, SegmentHitsBox) {
  const OrientedBox2 b{{10, 0}, 4, 2, 0};
  EXPECT_TRUE(segment_hits_box({0, 0}, {20, 0}, b));
  EXPECT_TRUE(segment_hits_box({0, 0}, {9, 0.5}, b));     // ends inside
  EXPECT_FALSE(segment_hits_box({0, 0}, {7.9, 0}, b));    // stops short
  EXPECT_FALSE(segment_hits_box({0, 2}, {20, 2}, b));     // passes beside
  EXPECT_TRUE(segment_hits_box({0, -5}, {20, 5}, OrientedBox2{{10, 0}, 4, 0.5, kPi / 4}));
}

struct VisCase {
  const char* name;
  std::vector<KnownBox> known;  // target is index 0
  ViewerSensor j;
  bool expect;
};

class VisibilityRule : public ::testing::TestWithParam<VisCase> {};

TEST_P(VisibilityRule, MatchesChapterDefinition) {
  const auto& c = GetParam();
  EXPECT_EQ(visible(c.known, 0, c.j), c.expect) << c.name;
}

INSTANTIATE_TEST_SUITE_P(Cases, VisibilityRule, ::testing::Values(
    VisCase{"no_occluder", {kb(20, 0, 4.5, 1.8)}, {{0, 0}, 1.8, 100}, true},
    VisCase{"fully_behind_truck", {kb(25, 0, 4.5, 1.8, kPi / 2), kb(10, 0, 2.5, 10, 0, 3.5)}, {{0, 0}, 1.8, 100}, false},
    VisCase{"partly_behind_truck", {kb(25, 14, 4.5, 1.8, kPi / 2), kb(10, 0, 2.5, 10, 0, 3.5)}, {{0, 0}, 1.8, 100}, true},
    VisCase{"in_front_of_truck", {kb(5, 0, 1.8, 1.0), kb(10, 0, 2.5, 10, 0, 3.5)}, {{0, 0}, 1.8, 100}, true},
    VisCase{"out_of_range", {kb(120, 0, 4.5, 1.8)}, {{0, 0}, 1.8, 100}, false},
    VisCase{"range_to_nearest_point", {kb(101, 0, 4.5, 1.8)}, {{0, 0}, 1.8, 100}, true},
    VisCase{"occluder_holding_viewer_ignored", {kb(20, 0, 4.5, 1.8), kb(0, 0, 4.5, 1.8)}, {{0.5, 0}, 1.8, 100}, true},
    VisCase{"two_occluders_each_partial", {kb(30, 0, 1.0, 6.0), kb(10, -1, 1, 2.2), kb(10, 1, 1, 2.2)}, {{0, 0}, 1.8, 100}, true}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Spatial, HeightExtensionLooksOverLowOccluders) {
  // A tall truck behind a low car: the 2-D chapter rule says hidden, the height extension sees it.
  const std::vector<KnownBox> known = {kb(30, 0, 10, 2.5, kPi / 2, 3.5), kb(8, 0, 1.8, 4.5, 0, 1.5)};
  const ViewerSensor j{{0, 0}, 2.0, 100};
  EXPECT_FALSE(visible(known, 0, j));
  EXPECT_TRUE(visible(known, 0, j, VisibilityConfig{true}));
  const std::vector<KnownBox> tall = {kb(30, 0, 4.5, 1.8, kPi / 2, 1.5), kb(8, 0, 2.5, 10, 0, 3.5)};
  EXPECT_FALSE(visible(tall, 0, j, VisibilityConfig{true}));
}

// A track's roof as a target: the highest point seen, at least its size class's roof. A thin slice of
// a truck's side (one face seen, 0.2 m deep) that spans 2.4 m of height is tall (3.5 m) though its
// footprint is a car's; a car's points (0.2 to 1.45 m) keep the car roof.
TEST(Spatial, KnownBoxTakesTheRoofOfItsSizeClass) {
  auto track_with = [](double z_low, double z_high) {
    Track t;
    t.box = OrientedBox2{{20, 5}, 0.2, 1.2, 0};
    for (int s = 0; s <= 10; ++s) t.points_world.emplace_back(20.0f, 5.0f, static_cast<float>(z_low + (z_high - z_low) * s / 10));
    return t;
  };
  const Eigen::Vector2d observer{0, 0};
  const KnownBox truck_side = known_box(track_with(0.6, 3.0), observer);
  EXPECT_NEAR(truck_side.z_top_m, 3.0, 1e-6);
  EXPECT_DOUBLE_EQ(truck_side.class_top_m, 3.5);
  const KnownBox car = known_box(track_with(0.2, 1.45), observer);
  EXPECT_NEAR(car.z_top_m, 1.45, 1e-6);
  EXPECT_DOUBLE_EQ(car.class_top_m, 1.5);
  Track long_low = track_with(1.0, 1.5);  // a long footprint is tall whatever its points show
  long_low.box.length_m = 8.0;
  EXPECT_DOUBLE_EQ(known_box(long_low, observer).class_top_m, 3.5);
  // As a target, the slice is seen over a 3.3 m occluder 2 m before it by a sensor at 4.3 m: the line
  // to the class roof (3.5 m) clears the occluder, the line to the highest point seen (3.0 m) does not.
  std::vector<KnownBox> known = {truck_side, KnownBox{OrientedBox2{{18, 4.5}, 0.5, 3.0, 0}, 3.3}};
  const ViewerSensor j{{0, 0}, 4.3, 100};
  EXPECT_TRUE(visible(known, 0, j, VisibilityConfig::extended()));
  known[0].class_top_m = 0.0;
  EXPECT_FALSE(visible(known, 0, j, VisibilityConfig::extended()));
}

// Shadow-casting visibility against Embree ground truth on synthetic multi-vehicle worlds, the map's
// buildings included as occluders, truth by truth.h (>= 10% of k's facing surface reached). Measured:
// chapter 2-D rule 90.1%, chapter + heights 94.8%, the run's extended rule 95.0% (per-frame objects, no
// tracks: the scenario-world figure is sim/test/visibility_agreement_test.cc). Asserted >= 85% / 94%
// so a regression shows.
TEST(Spatial, VisibilityAgreesWithRayTruth) {
  struct World { const char* name; synthetic::Scene s; };
  std::vector<World> worlds;
  worlds.push_back({"grid40_seed1", {synthetic::grid_network(3, 80), {}}});
  worlds.back().s.world = synthetic::place_vehicles(worlds.back().s.net, 40, 1);
  worlds.push_back({"cross25_seed2", {synthetic::cross_network(100, true), {}}});
  worlds.back().s.world = synthetic::place_vehicles(worlds.back().s.net, 25, 2);
  worlds.push_back({"red_light", synthetic::red_light(40)});
  for (int rule = 0; rule < 3; ++rule) {
    const VisibilityConfig config = rule == 0 ? VisibilityConfig::chapter() : rule == 1 ? VisibilityConfig{true} : VisibilityConfig::extended();
    const bool heights = rule > 0;
    VisibilityAgreement total;
    for (const auto& w : worlds) {
      auto scene = testing::make_scene(w.s.net, w.s.world);
      const auto a = measure_visibility_agreement(*scene, w.s.net, w.s.world, LidarConfig{}, ExtractionConfig{},
                                                  config, 7, true);
      std::printf("%-14s rule=%d: %d pairs, agreement %.4f (rule visible %d, truth visible %d, false visible %d, "
                  "false hidden %d)\n", w.name, rule, a.pairs, a.ratio(), a.rule_visible, a.truth_visible,
                  a.false_visible, a.false_hidden);
      total.pairs += a.pairs;
      total.agree += a.agree;
    }
    EXPECT_GT(total.pairs, 500);
    std::printf("overall rule=%d: %d pairs, agreement %.4f\n", rule, total.pairs, total.ratio());
    EXPECT_GE(total.ratio(), heights ? 0.94 : 0.85) << "rule=" << rule;
  }
}

// j's trajectory for the relevance tests: east along y = 0 at 10 m/s from the origin, one waypoint
// every 0.1 s (1 m).
Trajectory east_at_10mps(int waypoints) {
  Trajectory tj;
  for (int i = 0; i < waypoints; ++i) tj.waypoints.push_back(Waypoint{Pose2{i * 1.0, 0, 0}, Time::from_ms(100 * i), 10});
  return tj;
}

// k for the relevance tests: a 4.5 x 1.8 m car at `centre` driving north at 10 m/s.
Track north_at_10mps(Eigen::Vector2d centre) {
  Track k;
  k.box = OrientedBox2{centre, 4.5, 1.8, kPi / 2};
  k.velocity_mps = {0, 10};
  return k;
}

TEST(Relevance, TimeSlackCoversEarlyAndLateArrivals) {
  // j drives east at 10 m/s and passes x = 20 at t = 2 s; k drives north at 10 m/s on x = 20 and
  // reaches j's lane 3 s late (y0 = -50): boxes never meet at the same moment.
  const Trajectory tj = east_at_10mps(81);
  const Track k = north_at_10mps({20, -50});
  RelevanceConfig c;
  c.horizon_s = 8.0;
  EXPECT_FALSE(relevance(tj, 4.5, 1.8, k, Time{}, c).can_collide);
  // j occupies x = 20 (inflated: |x - 20| < 2.25 + 0.5 + 0.9) for t in [1.635, 2.365] s; k's front
  // reaches j's inflated side at y = -1.4 - 2.25, i.e. t = 4.635 s: late by 2.27 s beyond j's window.
  c.time_slack_s = 2.0;
  EXPECT_FALSE(relevance(tj, 4.5, 1.8, k, Time{}, c).can_collide);
  c.time_slack_s = 2.5;
  EXPECT_TRUE(relevance(tj, 4.5, 1.8, k, Time{}, c).can_collide);
  // At y = 10 moving north, k has already crossed j's lane: the window never reaches behind where it
  // is now, so no slack makes it relevant.
  Track past = k;
  past.box.center = {20, 10};
  c.time_slack_s = 5.0;
  EXPECT_FALSE(relevance(tj, 4.5, 1.8, past, Time{}, c).can_collide);
}

// The probe (j's boxes made once, circle and bound culling) answers as relevance() does, to the
// step, for random curving trajectories and random tracks, moving or parked, with and without slack.
TEST(Relevance, ProbeAgreesWithTheDirectTest) {
  RngStream rng(17, "relevance-probe");
  int relevant = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Trajectory tj;
    Pose2 p{rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(-kPi, kPi)};
    const double v = rng.uniform(0, 15), yaw_rate = rng.uniform(-0.3, 0.3);
    for (int i = 0; i <= 80; ++i) {
      tj.waypoints.push_back(Waypoint{p, Time::from_ms(100 * i), v});
      p = Pose2{p.x_m + v * 0.1 * std::cos(p.heading_rad), p.y_m + v * 0.1 * std::sin(p.heading_rad), p.heading_rad + yaw_rate * 0.1};
    }
    Track k;
    k.box = OrientedBox2{{rng.uniform(-25, 25), rng.uniform(-25, 25)}, rng.uniform(3, 12), rng.uniform(1.5, 2.6), rng.uniform(-kPi, kPi)};
    if (rng.bernoulli(0.7)) k.velocity_mps = {rng.uniform(-12, 12), rng.uniform(-12, 12)};
    RelevanceConfig c;
    c.horizon_s = 8.0;
    c.time_slack_s = rng.bernoulli(0.5) ? rng.uniform(0.5, 3) : 0.0;
    const Time now = Time::from_ms(100 * static_cast<int>(rng.uniform_int(0, 20)));
    const Relevance direct = relevance(tj, 4.5, 1.8, k, now, c);
    RelevanceProbe probe(tj, 4.5, 1.8, now, c);
    const Relevance probed = probe.relevance(RelevanceProbe::Target(k, c));
    ASSERT_EQ(probed.can_collide, direct.can_collide) << "trial " << trial;
    EXPECT_EQ(probed.ttc_s, direct.ttc_s) << "trial " << trial;
    relevant += direct.can_collide;
  }
  EXPECT_GT(relevant, 20) << "the draw must hold relevant pairs";
  EXPECT_LT(relevant, 280) << "and irrelevant ones";
}

TEST(Relevance, CrossingPathsCollide) {
  // j drives east at 10 m/s from the origin; k drives north at 10 m/s and reaches j's lane at t = 2 s.
  const Trajectory tj = east_at_10mps(61);
  const Track k = north_at_10mps({20, -20});
  const Relevance r = relevance(tj, 4.5, 1.8, k, Time{});
  EXPECT_TRUE(r.can_collide);
  // Contact when the boxes first touch: k's front (y = -20 + 2.25 + 10 t) meets j's inflated side
  // (0.9 + 0.5) while j's front (10 t + 2.25 + 0.5) has passed k's left edge (20 - 0.9).
  EXPECT_GT(r.ttc_s, 1.5);
  EXPECT_LT(r.ttc_s, 2.0);
  EXPECT_DOUBLE_EQ(r.inverse_ttc_ms, 1.0 / (r.ttc_s * 1000.0));

  Track away = k;
  away.velocity_mps = {0, -10};
  EXPECT_FALSE(relevance(tj, 4.5, 1.8, away, Time{}).can_collide);
  EXPECT_EQ(relevance(tj, 4.5, 1.8, away, Time{}).inverse_ttc_ms, 0.0);

  // A stopped car on j's path 32.75 m ahead: gap 32.75 - 2.25 - 0.5 - 2.25 = 27.75 m at 10 m/s.
  Track parked;
  parked.box = OrientedBox2{{32.75, 0}, 4.5, 1.8, 0};
  const Relevance rp = relevance(tj, 4.5, 1.8, parked, Time{});
  EXPECT_TRUE(rp.can_collide);
  EXPECT_NEAR(rp.ttc_s, 2.775, 0.05 + 1e-9);

  // Already overlapping: TTC 0, reciprocal clamped to 1.
  Track touching;
  touching.box = OrientedBox2{{3, 0}, 4.5, 1.8, 0};
  EXPECT_EQ(relevance(tj, 4.5, 1.8, touching, Time{}).inverse_ttc_ms, 1.0);
}

}  // namespace
}  // namespace autocast::perception
