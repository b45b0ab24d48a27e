// Surrogate safety measures against analytic geometry, and one constructed pair of trajectories per
// outcome class (head-on crash, passing in own lanes, late crossing, face-to-face standoff, timeout).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "results/metrics.h"
#include "results/ssm.h"

namespace autocast::results {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

MovingBox moving(double x, double y, double heading, double speed, double length = 4.0, double width = 2.0) {
  return {OrientedBox2{{x, y}, length, width, heading}, speed * Eigen::Vector2d(std::cos(heading), std::sin(heading))};
}

struct TtcCase {
  const char* name;
  MovingBox other;  // the ego is 4 x 2 at the origin, heading +x at 10 m/s
  double ttc_s;
};

TEST(Ssm, TimeToCollisionMatchesKinematics) {
  const MovingBox ego = moving(0, 0, 0, 10);
  const TtcCase cases[] = {
      {"head-on, 26 m gap, closing at 20 m/s", moving(30, 0, kPi, 10), 1.3},
      {"following a car at 5 m/s, 10 m gap", moving(14, 0, 0, 5), 2.0},
      {"crossing at right angles, both 20 m out", moving(20, -20, kPi / 2, 10), 1.7},
      {"touching now", moving(4, 0, kPi, 10), 0.0},
      {"opposite lanes, 1.5 m apart", moving(30, 3.5, kPi, 10), kInf},
      {"driving away", moving(-10, 0, kPi, 10), kInf},
      {"same speed, same lane", moving(10, 0, 0, 10), kInf},
      {"beyond the horizon", moving(404, 0, kPi, 10), kInf},
  };
  for (const auto& c : cases) {
    const double ttc = time_to_collision(ego, c.other);
    if (std::isinf(c.ttc_s)) {
      EXPECT_TRUE(std::isinf(ttc)) << c.name << ": " << ttc;
    } else {
      EXPECT_NEAR(ttc, c.ttc_s, 1e-9) << c.name;
    }
  }
  // Symmetric: the pair's TTC does not depend on who is the ego.
  EXPECT_NEAR(time_to_collision(moving(20, -20, kPi / 2, 10), ego), 1.7, 1e-9);
}

// Two vehicles on straight lines at constant speed, sampled every 20 ms for `seconds`.
using Motion = std::function<VehicleState(double t_s)>;

VehicleState at(int id, Role role, double x, double y, double heading, double speed) {
  VehicleState v;
  v.id = VehicleId{id};
  v.name = role == Role::kEgo ? "ego" : "collider";
  v.role = role;
  v.length_m = 4.0;
  v.width_m = 2.0;
  v.pose = {x, y, heading};
  v.speed_mps = speed;
  return v;
}

Metrics observe(const Motion& ego, const Motion& collider, double seconds) {
  Metrics m;
  for (std::int64_t t_ms = 0; t_ms <= static_cast<std::int64_t>(seconds * 1000); t_ms += 20) {
    const double t = t_ms / 1000.0;
    m.observe(WorldSnapshot{Time::from_ms(t_ms), {ego(t), collider(t)}});
  }
  return m;
}

// The ego drives +x from x = -30 at 10 m/s; a collider crosses its path going +y at 10 m/s, `delay_s`
// behind it. Both are 4 x 2, so the conflict area is the square |x|, |y| <= 1. The ego's rear leaves
// (x, y) at (x + 32) / 10 s, the collider's front reaches it at delay + (y + 28) / 10 s:
// PET = delay + (y - x - 4) / 10, smallest at x = 1, y = -1: delay - 0.6 s.
Metrics crossing(double delay_s) {
  return observe([](double t) { return at(0, Role::kEgo, -30 + 10 * t, 0, 0, 10); },
                 [delay_s](double t) { return at(1, Role::kCollider, 0, -30 + 10 * (t - delay_s), kPi / 2, 10); },
                 8.0 + delay_s);
}

TEST(Ssm, PostEncroachmentTimeOfALateCrossing) {
  // Raster cells of 0.25 m (the outermost centres 0.125 m inside the square: +0.025 s) and 20 ms
  // samples (+-0.02 s each side): within 0.07 s.
  for (double delay : {2.0, 2.5, 3.0}) {
    const SsmSummary s = crossing(delay).ssm();
    EXPECT_TRUE(s.conflict_area);
    EXPECT_NEAR(s.pet_s, delay - 0.6, 0.07) << delay;
    EXPECT_TRUE(std::isinf(s.min_ttc_s)) << "the collider is always behind: no collision course";
  }
}

TEST(OutcomeClass, LateCrossingIsANearMissByPet) {
  const Metrics late = crossing(2.0);  // PET 1.4 s
  EXPECT_FALSE(late.crashed());
  EXPECT_EQ(late.result(true).outcome, Outcome::kNearMiss);
  EXPECT_GT(late.result(true).closest_in_conflict_m, 2.0) << "near miss by time, not by distance";
  EXPECT_EQ(crossing(2.5).result(true).outcome, Outcome::kSafe);  // PET 1.9 s
}

TEST(OutcomeClass, HeadOnIsACrash) {
  const Metrics m = observe([](double t) { return at(0, Role::kEgo, -20 + 8 * t, 0, 0, 8); },
                            [](double t) { return at(1, Role::kCollider, 20 - 8 * t, 0, kPi, 8); }, 4.0);
  EXPECT_TRUE(m.crashed());
  EXPECT_EQ(m.result(false).outcome, Outcome::kCrash);
  EXPECT_NEAR(*m.crash_time_s(), 36.0 / 16.0, 0.021);  // gap 36 m closing at 16 m/s, 20 ms steps
  EXPECT_NEAR(m.result(false).min_ttc_s, 0.0, 1e-9);
}

TEST(OutcomeClass, PassingInOwnLanesIsSafe) {
  // Opposite directions in 3.5 m lanes, 1.5 m apart at the closest: not a near miss.
  const Metrics m = observe([](double t) { return at(0, Role::kEgo, -40 + 10 * t, 0, 0, 10); },
                            [](double t) { return at(1, Role::kCollider, 40 - 10 * t, 3.5, kPi, 10); }, 8.0);
  const RunResult r = m.result(true);
  EXPECT_NEAR(r.closest_distance_m, 1.5, 1e-9);
  EXPECT_TRUE(std::isinf(r.min_ttc_s));
  EXPECT_TRUE(std::isinf(r.pet_s)) << "the swept paths never overlap";
  EXPECT_TRUE(std::isinf(r.closest_in_conflict_m));
  EXPECT_EQ(r.outcome, Outcome::kSafe);
}

TEST(OutcomeClass, WaitingInOwnLaneWhileTrafficPassesIsSafe) {
  // The ego waits at x = 0 in its lane while an oncoming car passes 1.5 m beside it (at t = 2 s), then
  // pulls into that lane from t = 5 s: the car was in what became the conflict area, the ego was not.
  const auto ego = [](double t) {
    const double y = t < 5 ? 0.0 : std::min(3.5, 3.5 * (t - 5));
    return at(0, Role::kEgo, t < 5 ? 0.0 : 5 * (t - 5), y, 0, t < 5 ? 0.0 : 5);
  };
  const Metrics m = observe(ego, [](double t) { return at(1, Role::kCollider, 20 - 10 * t, 3.5, kPi, 10); }, 9.0);
  const RunResult r = m.result(true);
  EXPECT_NEAR(r.closest_distance_m, 1.5, 1e-9);
  EXPECT_TRUE(std::isinf(r.closest_in_conflict_m));
  EXPECT_GT(r.pet_s, 2.0);  // the car left the ego's later path ~2.5 s before the ego got there
  EXPECT_EQ(r.outcome, Outcome::kSafe);
}

TEST(OutcomeClass, StoppedAtTheEdgeOfACrossingCarsPathIsANearMiss) {
  // The ego (north-bound, 4 m long) waits at y = 0, its front 0.5 m short of the path of a car crossing
  // east-bound at y = 3.5 (2 m wide) at 10 m/s, which passes at t = 2 s; the ego crosses that path from
  // t = 5 s. The car was in what became the conflict area, the ego was not, but their headings cross:
  // 0.5 m is a near miss (at opposite headings it would not be: WaitingInOwnLaneWhileTrafficPassesIsSafe).
  const auto ego = [](double t) { return at(0, Role::kEgo, 0, t < 5 ? 0.0 : 5 * (t - 5), kPi / 2, t < 5 ? 0.0 : 5); };
  const Metrics m = observe(ego, [](double t) { return at(1, Role::kCollider, -20 + 10 * t, 3.5, 0, 10); }, 8.0);
  const RunResult r = m.result(true);
  EXPECT_NEAR(r.closest_distance_m, 0.5, 1e-9);
  EXPECT_NEAR(r.closest_in_conflict_m, 0.5, 1e-9);
  EXPECT_GT(r.pet_s, 1.5) << "not a near miss by time";
  EXPECT_GT(r.min_ttc_s, 1.5) << "nor by TTC";
  EXPECT_EQ(r.outcome, Outcome::kNearMiss);
  // 2.5 m short of that path: beyond the chapter's 2 m, safe.
  const auto farther = [](double t) { return at(0, Role::kEgo, 0, t < 5 ? -2.0 : -2 + 5 * (t - 5), kPi / 2, t < 5 ? 0.0 : 5); };
  EXPECT_EQ(observe(farther, [](double t) { return at(1, Role::kCollider, -20 + 10 * t, 3.5, 0, 10); }, 8.0).result(true).outcome,
            Outcome::kSafe);
}

TEST(OutcomeClass, FaceToFaceStandoffIsADeadlock) {
  // Both brake to a stop 5 m apart in the same lane and stay there; the ego never gets through.
  const auto stop_at = [](double t, double x0, double dir) {
    const double tt = std::min(t, 2.0);  // 5 m/s, braking at 2.5 m/s^2 for 2 s: 5 m
    return std::pair{x0 + dir * (5 * tt - 1.25 * tt * tt), t < 2.0 ? 5 - 2.5 * t : 0.0};
  };
  const Metrics m = observe(
      [&](double t) { const auto [x, v] = stop_at(t, -9.5, 1); return at(0, Role::kEgo, x, 0, 0, v); },
      [&](double t) { const auto [x, v] = stop_at(t, 9.5, -1); return at(1, Role::kCollider, x, 0, kPi, v); }, 10.0);
  EXPECT_FALSE(m.crashed());
  EXPECT_TRUE(m.deadlocked());
  EXPECT_EQ(m.result(false).outcome, Outcome::kDeadlock);
  EXPECT_NEAR(*m.deadlock_time_s(), 6.97, 0.021);  // below 0.1 m/s from 1.96 s, then 5 s
}

TEST(OutcomeClass, EgoThatNeverGoesIsIncomplete) {
  // The ego waits at its stop line (x = -10) for the whole run; the collider crosses far ahead of it.
  const Metrics m = observe([](double) { return at(0, Role::kEgo, -10, 0, 0, 0); },
                            [](double t) { return at(1, Role::kCollider, 0, -30 + 10 * t, kPi / 2, 10); }, 6.0);
  EXPECT_EQ(m.result(false).outcome, Outcome::kIncomplete);
  EXPECT_EQ(m.result(true).outcome, Outcome::kSafe);
}

}  // namespace
}  // namespace autocast::results
