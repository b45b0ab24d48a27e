// The plausibility rule (perception/plausibility.h) on hand-made layouts: the receiver at the origin
// looking along +x, a truck it tracks 10 m ahead across its view, so the space behind the truck is
// hidden from it and the open road beside it is not.
#include "perception/plausibility.h"

#include <gtest/gtest.h>

#include <cmath>

namespace autocast::perception {
namespace {

// A track of a box with points on its sides up to `top`.
Track box_track(double x, double y, double length, double width, double heading, double top, int sender = -1) {
  Track t;
  t.box = {{x, y}, length, width, heading};
  const auto c = t.box.corners();
  for (double z : {0.5, top / 2, top})
    for (std::size_t k = 0; k < 4; ++k)
      for (int s = 0; s < 10; ++s) {
        const Eigen::Vector2d p = c[k] + (c[(k + 1) % 4] - c[k]) * (s / 10.0);
        t.points_world.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(z));
      }
  if (sender >= 0) {
    t.shared = true;
    t.sender = VehicleId{sender};
  }
  return t;
}

ReceivedClaim claim(double x, double y, int sender, Eigen::Vector3d sender_sensor) {
  return {box_track(x, y, 4.6, 1.9, 0.0, 1.5, sender), sender_sensor};
}

struct Layout {
  VehicleState self;
  Eigen::Vector3d sensor{0, 0, 1.9};
  std::vector<Track> own{box_track(10, 0, 10, 2.5, kPi / 2, 3.8)};  // a truck across the view
  Layout() {
    self.id = VehicleId{0};
    self.length_m = 4.6;
    self.width_m = 1.9;
  }
  std::vector<Verdict> check(const std::vector<ReceivedClaim>& claims, PlausibilityConfig c = {}) const {
    return check_plausibility(own, self, sensor, claims, Time{}, c);
  }
};

const Eigen::Vector3d kSenderA{40, -8, 1.9};   // the sender of the claims under test
const Eigen::Vector3d kWitnessB{25, 25, 1.9};  // another sender, with a clear view behind the truck

TEST(Plausibility, PhantomInObservedFreeSpaceIsRejected) {
  const Layout l;
  EXPECT_EQ(l.check({claim(20, 12, 1, kSenderA)}), std::vector<Verdict>{Verdict::kFreeSpace}) << "open road, in view";
  EXPECT_EQ(l.check({claim(6, -10, 1, kSenderA)}), std::vector<Verdict>{Verdict::kFreeSpace});
}

TEST(Plausibility, HonestObjectBehindAnOccluderIsKept) {
  const Layout l;
  EXPECT_EQ(l.check({claim(25, 0, 1, kSenderA)}), std::vector<Verdict>{Verdict::kAccepted});
}

TEST(Plausibility, OutOfRangeIsNotFreeSpace) {
  const Layout l;
  PlausibilityConfig c;
  c.range_m = 30;
  EXPECT_EQ(l.check({claim(50, 30, 1, kSenderA)}, c), std::vector<Verdict>{Verdict::kAccepted});
  c.range_m = 100;
  EXPECT_EQ(l.check({claim(50, 30, 1, kSenderA)}, c), std::vector<Verdict>{Verdict::kFreeSpace});
}

TEST(Plausibility, WhatTheReceiverTracksIsItsOwn) {
  const Layout l;
  EXPECT_EQ(l.check({claim(11, 0.5, 1, kSenderA)}), std::vector<Verdict>{Verdict::kOwn});
}

TEST(Plausibility, WitnessWhoSharesTheAreaButNothingThereContradicts) {
  const Layout l;
  // B sees (25, 0) and shares a car 9.4 m from it, (30, 8), but nothing at (25, 0): contradicted.
  const std::vector<ReceivedClaim> claims{claim(25, 0, 1, kSenderA), claim(30, 8, 2, kWitnessB)};
  const auto v = l.check(claims);
  EXPECT_EQ(v[0], Verdict::kContradicted);
  // And A, who sees (30, 8) and shares (25, 0) but nothing at (30, 8), contradicts B's car the same way.
  EXPECT_EQ(v[1], Verdict::kContradicted);
  // Two witnesses needed: one is not enough.
  PlausibilityConfig two;
  two.witnesses = 2;
  EXPECT_EQ(l.check(claims, two), (std::vector<Verdict>{Verdict::kAccepted, Verdict::kAccepted}));
}

TEST(Plausibility, SilenceIsNoContradiction) {
  const Layout l;
  // B sees (25, 0) but shares only a car far from it: senders share what they think the receiver
  // cannot see, so saying nothing about an area is normal.
  EXPECT_EQ(l.check({claim(25, 0, 1, kSenderA), claim(40, 30, 2, kWitnessB)})[0], Verdict::kAccepted);
  PlausibilityConfig wide;
  wide.around_m = 50;
  EXPECT_EQ(l.check({claim(25, 0, 1, kSenderA), claim(40, 30, 2, kWitnessB)}, wide)[0], Verdict::kContradicted);
}

TEST(Plausibility, WitnessReportingTheObjectSupportsIt) {
  const Layout l;
  const auto v = l.check({claim(25, 0, 1, kSenderA), claim(25.8, 0.4, 2, kWitnessB)});
  EXPECT_EQ(v[0], Verdict::kAccepted);
  EXPECT_EQ(v[1], Verdict::kAccepted);
}

TEST(Plausibility, ShiftedObjectIsContradictedByWhoSeesBothSpots) {
  const Layout l;
  // B reports the car where it is (25, 0); A reports it 5 m off, at (25, -5), still behind the truck.
  const auto v = l.check({claim(25, -5, 1, kSenderA), claim(25, 0, 2, kWitnessB)});
  EXPECT_EQ(v[0], Verdict::kContradicted);
  EXPECT_EQ(v[1], Verdict::kContradicted) << "and A, who sees (25, 0) too, contradicts B: one witness each";
  PlausibilityConfig two;
  two.witnesses = 2;
  EXPECT_EQ(l.check({claim(25, -5, 1, kSenderA), claim(25, 0, 2, kWitnessB)}, two),
            (std::vector<Verdict>{Verdict::kAccepted, Verdict::kAccepted}));
}

TEST(Plausibility, TheObjectItselfIsNoWitness) {
  const Layout l;
  // The sender B is the car A reports (B's sensor inside the claimed box): B never reports itself.
  const auto v = l.check({claim(25, 0, 1, kSenderA), claim(30, 8, 2, Eigen::Vector3d(25.5, 0, 1.9))});
  EXPECT_EQ(v[0], Verdict::kAccepted);
}

TEST(Plausibility, HiddenFromTheWitnessIsNoContradiction) {
  const Layout l;
  // A witness whose view of (25, 0) the receiver's truck blocks (it stands on the receiver's side).
  const auto v = l.check({claim(25, 0, 1, kSenderA), claim(30, 8, 2, Eigen::Vector3d(-5, 0.5, 1.9))});
  EXPECT_EQ(v[0], Verdict::kAccepted);
}

// A scan from the receiver's sensor: returns at `range` over the azimuths [from, to] degrees, 0.25
// degrees apart, at 1 m height (a wall of returns; a ray's height varies little along its way).
PointCloud scan(double from_deg, double to_deg, double range, double z = 1.0) {
  PointCloud c;
  c.sensor_pose = Eigen::Isometry3d::Identity();
  c.sensor_pose.translation() = Eigen::Vector3d(0, 0, 1.0);
  for (double a = from_deg; a <= to_deg; a += 0.25)
    c.points_world.emplace_back(static_cast<float>(range * std::cos(a * kPi / 180)),
                                static_cast<float>(range * std::sin(a * kPi / 180)), static_cast<float>(z));
  return c;
}

TEST(Plausibility, WithAScanFreeSpaceIsWhereTheRaysWentThrough) {
  const Layout l;
  const std::vector<ReceivedClaim> claims{claim(25, 12, 1, kSenderA)};  // at azimuth ~25.6 degrees, ~28 m
  const auto with = [&](const PointCloud& cloud, PlausibilityConfig c = {}) {
    return check_plausibility(l.own, l.self, l.sensor, claims, Time{}, c, &cloud);
  };
  EXPECT_EQ(with(scan(15, 35, 60)), std::vector<Verdict>{Verdict::kFreeSpace}) << "rays pass beyond it";
  EXPECT_EQ(with(scan(15, 35, 15)), std::vector<Verdict>{Verdict::kAccepted})
      << "the rays end short of it (something the receiver does not track, e.g. a building): not observed";
  EXPECT_EQ(with(scan(15, 35, 27.7)), std::vector<Verdict>{Verdict::kOwn}) << "returns inside it: something is there";
  PlausibilityConfig strict;
  strict.free_rays = 1000;
  EXPECT_EQ(with(scan(15, 35, 60), strict), std::vector<Verdict>{Verdict::kAccepted}) << "fewer rays than free_rays";
}

TEST(Plausibility, ClaimsAreMovedToNowByTheirVelocity) {
  const Layout l;
  // Captured 1 s ago at (20, 12), in view; at 12 m/s south it is now behind the truck at (20, 0).
  ReceivedClaim c = claim(20, 12, 1, kSenderA);
  c.track.velocity_mps = {0, -12};
  c.track.last_update = Time::from_seconds(0);
  EXPECT_EQ(check_plausibility(l.own, l.self, l.sensor, std::vector<ReceivedClaim>{c}, Time::from_seconds(1), {}),
            std::vector<Verdict>{Verdict::kAccepted});
  EXPECT_EQ(check_plausibility(l.own, l.self, l.sensor, std::vector<ReceivedClaim>{c}, Time::from_seconds(0), {}),
            std::vector<Verdict>{Verdict::kFreeSpace});
}

}  // namespace
}  // namespace autocast::perception
