// The collective-perception bookkeeping (sim/cp_metrics.h) on hand-made inputs: channel busy ratio
// as the union of busy spans, PRR bins, age of information, TTC conflicts between vehicle pairs.
#include <gtest/gtest.h>

#include "sim/cp_metrics.h"

namespace autocast::sim {
namespace {

Time ms(double v) { return Time::from_seconds(v / 1e3); }

TEST(CpMetrics, ChannelBusyRatioCountsOverlapsOnceAndClipsToTheInterval) {
  CpMetrics m;
  // Node 1: 10-30 ms and 20-40 ms overlap (30 ms busy), 90-120 ms runs past the 100 ms interval (10 ms).
  m.add_busy(1, ms(10), ms(30));
  m.add_busy(1, ms(20), ms(40));
  m.add_busy(1, ms(90), ms(120));
  // Node 2 heard nothing; node 3 is not present (its spans are dropped with the interval).
  m.add_busy(3, ms(0), ms(50));
  m.end_interval({1, 2}, ms(100));
  m.add_busy(2, ms(0), ms(100));
  m.end_interval({1, 2}, ms(100));
  const auto r = m.result();
  EXPECT_EQ(r.cbr_samples, 4);
  EXPECT_NEAR(r.cbr_mean, (0.4 + 0.0 + 0.0 + 1.0) / 4, 1e-12);
  EXPECT_NEAR(r.cbr_max, 1.0, 1e-12);
  EXPECT_NEAR(r.vehicle_seconds, 0.4, 1e-12);  // 2 vehicles x 2 intervals x 0.1 s
}

TEST(CpMetrics, ObjectsPerVehicleSecondAndAgeOfInformation) {
  CpMetrics m;
  m.add_sent(3);
  m.add_sent();
  for (double age : {20.0, 40.0, 60.0, 80.0}) m.add_age(age);
  m.end_interval({1, 2}, ms(100));
  const auto r = m.result();
  EXPECT_EQ(r.objects_sent, 4);
  EXPECT_NEAR(r.objects_per_vehicle_s(), 4 / 0.2, 1e-9);
  EXPECT_EQ(r.aoi_samples, 4);
  EXPECT_NEAR(r.aoi_mean_ms, 50.0, 1e-12);
  EXPECT_NEAR(r.aoi_max_ms, 80.0, 1e-12);
}

// The per-interval rows: each interval's own counts, and awareness as the difference of the running totals.
TEST(CpMetrics, SeriesHoldsEachIntervalsOwnFigures) {
  CpMetrics m;
  m.add_sent(3);
  m.add_age(10);
  m.add_busy(1, ms(0), ms(50));
  m.end_interval({1, 2}, ms(100), ms(100), {1.5, 1.75, 2});  // two samples: own 0.75, combined 0.875
  m.add_sent(1);
  m.end_interval({1}, ms(100), ms(200), {1.5, 2.75, 3});     // one more sample: own 0, combined 1
  const auto r = m.result();
  ASSERT_EQ(r.series.size(), 2u);
  EXPECT_EQ(r.series[0], (results::CpIntervalRow{0.1, 2, 2, 0.75, 0.875, 0.25, 3, 1}));
  EXPECT_EQ(r.series[1], (results::CpIntervalRow{0.2, 1, 1, 0.0, 1.0, 0.0, 1, 0}));
}

TEST(CpMetrics, PacketReceptionRatioByDistanceBin) {
  CpMetricsConfig c;
  c.prr_bin_m = 50;
  CpMetrics m(c);
  m.add_reception(10, true);
  m.add_reception(49.9, false);
  m.add_reception(120, true);
  const auto r = m.result();
  ASSERT_EQ(r.prr.size(), 2u);  // the empty 50-100 m bin is left out
  EXPECT_EQ(r.prr[0], (results::PrrDistanceBin{0, 50, 2, 1}));
  EXPECT_EQ(r.prr[1], (results::PrrDistanceBin{100, 150, 1, 1}));
  EXPECT_NEAR(*r.prr_between(0, 200), 2.0 / 3.0, 1e-12);
  EXPECT_FALSE(r.prr_between(200, 400));
}

results::MovingBox car(double x, double y, double heading, double speed) {
  results::MovingBox b;
  b.box = OrientedBox2{{x, y}, 4.5, 1.8, heading};
  b.velocity = Eigen::Vector2d(std::cos(heading), std::sin(heading)) * speed;
  return b;
}

TEST(CpMetrics, TtcConflictsAndContactsArePairsCountedOnce) {
  CpMetrics m;  // TTC threshold 1.5 s
  // 1 and 2 head at each other 20 m apart (gap 15.5 m) at 10 m/s each: TTC 0.775 s. 3 follows 2 at its
  // speed 30 m behind: never closing. 4 is far away.
  const double pi = 3.14159265358979;
  m.observe_pairs({{1, car(0, 0, 0, 10)}, {2, car(20, 0, pi, 10)}, {3, car(50, 0, pi, 10)}, {4, car(500, 0, 0, 30)}});
  m.observe_pairs({{1, car(5, 0, 0, 10)}, {2, car(15, 0, pi, 10)}});  // the same pair again: still one
  auto r = m.result();
  EXPECT_EQ(r.conflicts, 1);
  EXPECT_EQ(r.contacts, 0);
  m.observe_pairs({{1, car(8, 0, 0, 0)}, {2, car(11, 0, pi, 0)}});  // boxes overlap: a contact
  r = m.result();
  EXPECT_EQ(r.conflicts, 1);
  EXPECT_EQ(r.contacts, 1);
  // Two cars side by side in adjacent lanes, same speed: no conflict.
  CpMetrics lanes;
  lanes.observe_pairs({{1, car(0, 0, 0, 15)}, {2, car(0, 3.5, 0, 15)}});
  EXPECT_EQ(lanes.result().conflicts, 0);
}

// PET over the cells both covered, and the 2 m rule, count only for crossing paths.
TEST(CpMetrics, PetAndDistanceConflictsNeedCrossingPaths) {
  const double pi = 3.14159265358979;
  // 1 drives east through (0, 0) at t = 0; 2 drives north through the same spot 1.0 s later: PET 1 s.
  CpMetrics cross;
  cross.observe_pairs({{1, car(0, 0, 0, 10)}, {2, car(0, -40, pi / 2, 10)}}, ms(0));
  cross.observe_pairs({{1, car(10, 0, 0, 10)}, {2, car(0, 0, pi / 2, 10)}}, ms(1000));
  EXPECT_EQ(cross.result().conflicts, 1);
  // The same 1 s apart, but 2 follows 1 in its lane: rear-end spacing, no conflict.
  CpMetrics follow;
  follow.observe_pairs({{1, car(0, 0, 0, 10)}, {2, car(-10, 0, 0, 10)}}, ms(0));
  follow.observe_pairs({{1, car(10, 0, 0, 10)}, {2, car(0, 0, 0, 10)}}, ms(1000));
  EXPECT_EQ(follow.result().conflicts, 0);
  // 2 seconds apart: PET beyond the threshold.
  CpMetrics late;
  late.observe_pairs({{1, car(0, 0, 0, 10)}, {2, car(0, -40, pi / 2, 10)}}, ms(0));
  late.observe_pairs({{1, car(20, 0, 0, 10)}, {2, car(0, 0, pi / 2, 10)}}, ms(2000));
  EXPECT_EQ(late.result().conflicts, 0);
  // Within 2 m while crossing (both standing, so no TTC): a conflict; oncoming cars 1.6 m apart are not.
  CpMetrics near;
  near.observe_pairs({{1, car(0, 0, 0, 0)}, {2, car(3.2, 3.0, pi / 2, 0)}}, ms(0));
  EXPECT_EQ(near.result().conflicts, 1);
  CpMetrics passing;
  passing.observe_pairs({{1, car(0, 0, 0, 15)}, {2, car(0, 3.4, pi, 15)}}, ms(0));
  EXPECT_EQ(passing.result().conflicts, 0);
}

}  // namespace
}  // namespace autocast::sim
