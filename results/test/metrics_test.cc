// Metrics on hand-made snapshots: contacts and closest distance against analytic geometry,
// deadlock timing, time-series sampling.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <tuple>

#include "results/metrics.h"

namespace autocast::results {
namespace {

constexpr double kTol = 1e-9;  // pure geometry: exact up to rounding

VehicleState vehicle(int id, std::string name, Role role, double x, double y, double heading, double length = 4.0,
                     double width = 2.0, double speed = 10.0) {
  VehicleState v;
  v.id = VehicleId{id};
  v.name = std::move(name);
  v.role = role;
  v.length_m = length;
  v.width_m = width;
  v.pose = {x, y, heading};
  v.speed_mps = speed;
  return v;
}

WorldSnapshot snapshot(std::int64_t t_ms, std::vector<VehicleState> vs) {
  return WorldSnapshot{Time::from_ms(t_ms), std::move(vs)};
}

struct GeometryCase {
  const char* name;
  double x, y, heading, length, width;  // the collider; the ego is 4 x 2 at the origin facing +x
  double distance_m;
  bool contact;
};

TEST(Metrics, ContactAndClosestDistanceMatchGeometry) {
  const double s2 = std::sqrt(2.0);
  const GeometryCase cases[] = {
      {"nose to tail, touching", 4.0, 0.0, 0.0, 4.0, 2.0, 0.0, true},
      {"overlapping", 3.0, 0.5, 0.3, 4.0, 2.0, 0.0, true},
      {"half a metre ahead", 4.5, 0.0, 0.0, 4.0, 2.0, 0.5, false},
      {"side by side, 1 m gap", 0.0, 3.0, 0.0, 4.0, 2.0, 1.0, false},
      {"crossing at 90 deg, 1 m gap", 0.0, 4.0, kPi / 2, 4.0, 2.0, 1.0, false},
      {"corner to corner", 5.0, 3.0, 0.0, 4.0, 2.0, s2, false},
      // A 2x2 square turned 45 deg points a corner at the ego's front face (x = 2): gap = 4 - sqrt2 - 2.
      {"diamond corner to face", 4.0, 0.0, kPi / 4, 2.0, 2.0, 2.0 - s2, false},
      {"head-on, opposite heading", 10.0, 0.0, kPi, 4.0, 2.0, 6.0, false},
  };
  for (const auto& c : cases) {
    Metrics m;
    m.observe(snapshot(0, {vehicle(0, "ego", Role::kEgo, 0, 0, 0),
                           vehicle(1, "collider", Role::kCollider, c.x, c.y, c.heading, c.length, c.width)}));
    EXPECT_NEAR(m.closest_distance_m(), c.distance_m, kTol) << c.name;
    EXPECT_EQ(m.crashed(), c.contact) << c.name;
    EXPECT_EQ(m.result(true).outcome == Outcome::kCrash, c.contact) << c.name;
  }
}

TEST(Metrics, BackgroundContactsWithActorsOnly) {
  // bg1 overlaps bg2 (ignored: SUMO traffic among itself) and the occluder (a contact, not a crash).
  Metrics m;
  m.observe(snapshot(0, {vehicle(0, "ego", Role::kEgo, 0, 0, 0), vehicle(1, "truck", Role::kOccluder, 50, 0, 0),
                         vehicle(2, "bg1", Role::kBackground, 53, 0, 0), vehicle(3, "bg2", Role::kBackground, 55, 0, 0)}));
  ASSERT_EQ(m.contacts().size(), 1u);
  EXPECT_EQ(m.contacts()[0].a, "truck");
  EXPECT_EQ(m.contacts()[0].b, "bg1");
  EXPECT_FALSE(m.crashed());
  ASSERT_TRUE(m.first_contact_s().has_value());

  MetricsParams any;
  any.crash_requires_ego = false;
  Metrics strict(any);
  strict.observe(snapshot(0, {vehicle(0, "ego", Role::kEgo, 0, 0, 0), vehicle(1, "truck", Role::kOccluder, 50, 0, 0),
                              vehicle(2, "bg1", Role::kBackground, 53, 0, 0)}));
  EXPECT_TRUE(strict.crashed());

  Metrics hit;  // a background car into the ego is a crash
  hit.observe(snapshot(0, {vehicle(0, "ego", Role::kEgo, 0, 0, 0), vehicle(5, "bg", Role::kBackground, -3.5, 0.2, 0)}));
  EXPECT_TRUE(hit.crashed());
  EXPECT_EQ(hit.result(false).outcome, Outcome::kCrash);
}

TEST(Metrics, ContactOnsetTimesAndClosestApproach) {
  // Collider drives toward a stationary ego at 10 m/s, touches at t = 1.0 s, stays, backs off, returns.
  Metrics m;
  const double xs[] = {14.0, 11.0, 8.0, 5.0, 4.0, 3.8, 3.9, 6.0, 4.0};  // every 250 ms
  for (int k = 0; k < 9; ++k)
    m.observe(snapshot(250 * k, {vehicle(0, "ego", Role::kEgo, 0, 0, 0, 4, 2, 0.0),
                                 vehicle(1, "collider", Role::kCollider, xs[k], 0, kPi)}));
  ASSERT_EQ(m.contacts().size(), 2u);  // onset at 1.0 s and again at 2.0 s
  EXPECT_NEAR(m.contacts()[0].t_s, 1.0, kTol);
  EXPECT_NEAR(m.contacts()[1].t_s, 2.0, kTol);
  EXPECT_EQ(m.contacts()[0].role_a, Role::kEgo);
  EXPECT_NEAR(*m.crash_time_s(), 1.0, kTol);
  EXPECT_NEAR(*m.first_contact_s(), 1.0, kTol);
  EXPECT_NEAR(m.closest_distance_m(), 0.0, kTol);
  EXPECT_NEAR(*m.closest_time_s(), 1.0, kTol);
  EXPECT_EQ(m.steps(), 9);
}

TEST(Metrics, ClosestDistanceIsTheMinimumOverTime) {
  Metrics m;
  const double ys[] = {10.0, 6.0, 3.5, 4.0, 8.0};  // side gap = y - 2
  for (int k = 0; k < 5; ++k)
    m.observe(snapshot(100 * k, {vehicle(0, "ego", Role::kEgo, 0, 0, 0), vehicle(1, "collider", Role::kCollider, 0, ys[k], 0)}));
  EXPECT_NEAR(m.closest_distance_m(), 1.5, kTol);
  EXPECT_NEAR(*m.closest_time_s(), 0.2, kTol);
  // 1.5 m apart but never in each other's swept path: close, not a near miss.
  EXPECT_EQ(m.result(true).outcome, Outcome::kSafe);
  EXPECT_FALSE(m.crash_time_s().has_value());
}

// Face to face 8 m apart (within outcome.block_ahead_m), both stopped from t = 1 s; steps of 20 ms.
// Returns the metrics after t_end.
Metrics run_stopped(double ego_speed_late, std::int64_t t_end_ms, std::int64_t jump_at_ms = -1) {
  Metrics m;
  for (std::int64_t t = 0; t <= t_end_ms; t += 20) {
    const bool stopped = t >= 1000;
    const double ego_speed = stopped ? (t >= 3000 ? ego_speed_late : 0.0) : 5.0;
    const double ego_x = (jump_at_ms >= 0 && t >= jump_at_ms) ? 1.0 : 0.0;  // a 1 m move while "stopped"
    m.observe(snapshot(t, {vehicle(0, "ego", Role::kEgo, ego_x, 0, 0, 4, 2, ego_speed),
                           vehicle(1, "collider", Role::kCollider, 12, 0, kPi, 4, 2, stopped ? 0.05 : 5.0)}));
  }
  return m;
}

TEST(Metrics, DeadlockAfterFiveSecondsBothStopped) {
  Metrics m = run_stopped(0.0, 10000);
  ASSERT_TRUE(m.deadlocked());
  // Stopped since t = 1.00 s; "> 5 s" first holds at 6.02 s (6.00 s is exactly 5 s).
  EXPECT_NEAR(*m.deadlock_time_s(), 6.02, kTol);
  EXPECT_EQ(m.result(false).outcome, Outcome::kDeadlock);
  // A standoff the ego later got out of (it reached its goal) is no deadlock.
  EXPECT_NE(m.result(true).outcome, Outcome::kDeadlock);

  Metrics early = run_stopped(0.0, 6000);
  EXPECT_FALSE(early.deadlocked());
}

TEST(Metrics, DeadlockClockRestarts) {
  // The ego creeps faster than the stop threshold from t = 3 s: never both stopped long enough.
  EXPECT_FALSE(run_stopped(0.2, 20000).deadlocked());
  // A 1 m move at t = 4 s (progress) restarts the clock: deadlock at 4 + 5.02 s.
  Metrics m = run_stopped(0.0, 20000, 4000);
  ASSERT_TRUE(m.deadlocked());
  EXPECT_NEAR(*m.deadlock_time_s(), 9.02, kTol);
}

TEST(Metrics, StoppedApartIsNoDeadlock) {
  // Both stopped 30 m apart, or side by side in their own lanes: neither blocks the other.
  for (const auto& [x, y, heading] : {std::tuple{30.0, 0.0, kPi}, std::tuple{0.0, 3.5, kPi}}) {
    Metrics m;
    for (std::int64_t t = 0; t <= 10000; t += 20)
      m.observe(snapshot(t, {vehicle(0, "ego", Role::kEgo, 0, 0, 0, 4, 2, 0.0),
                             vehicle(1, "collider", Role::kCollider, x, y, heading, 4, 2, 0.0)}));
    EXPECT_FALSE(m.deadlocked()) << x << " " << y;
  }
}

TEST(Metrics, NoDeadlockAfterACrash) {
  Metrics m;
  for (std::int64_t t = 0; t <= 10000; t += 20)
    m.observe(snapshot(t, {vehicle(0, "ego", Role::kEgo, 0, 0, 0, 4, 2, 0.0),
                           vehicle(1, "collider", Role::kCollider, 3.9, 0, kPi, 4, 2, 0.0)}));
  EXPECT_TRUE(m.crashed());
  EXPECT_FALSE(m.deadlocked());
  EXPECT_EQ(m.result(false).outcome, Outcome::kCrash);
  EXPECT_EQ(m.contacts().size(), 1u);  // one contact, held
}

TEST(Metrics, SeriesSamplesActorsEveryPeriod) {
  Metrics m;  // default period 0.1 s
  for (std::int64_t t = 0; t <= 1000; t += 20)
    m.observe(snapshot(t, {vehicle(0, "ego", Role::kEgo, t * 0.01, 0, 0), vehicle(1, "bg", Role::kBackground, 50, 50, 0),
                           vehicle(2, "collider", Role::kCollider, 100, 0, kPi)}));
  ASSERT_EQ(m.series().size(), 22u);  // t = 0.0, 0.1, ..., 1.0: 11 samples x 2 actors
  EXPECT_EQ(m.series()[0].actor, "ego");
  EXPECT_EQ(m.series()[1].actor, "collider");
  EXPECT_NEAR(m.series()[2].t_s, 0.1, kTol);
  EXPECT_NEAR(m.series()[2].x_m, 1.0, kTol);
  EXPECT_NEAR(m.series()[21].t_s, 1.0, kTol);

  MetricsParams every;
  every.series_period_s = 0.0;
  Metrics all(every);
  for (std::int64_t t = 0; t < 200; t += 20) all.observe(snapshot(t, {vehicle(0, "ego", Role::kEgo, 0, 0, 0)}));
  EXPECT_EQ(all.series().size(), 10u);
}

}  // namespace
}  // namespace autocast::results
