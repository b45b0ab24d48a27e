// The attacks' forging (sim/attack.h) on hand-made tracks, without SUMO.
#include "sim/attack.h"

#include <gtest/gtest.h>

#include "perception/objects.h"

namespace autocast::sim {
namespace {

using scenarios::AttackConfig;
using scenarios::AttackKind;

perception::Track track(int id, double x, double y, Eigen::Vector2d v, int truth) {
  perception::Track t;
  t.id = TrackId{id};
  t.box = {{x, y}, 4.6, 1.9, 0};
  t.velocity_mps = v;
  t.truth_vehicle = VehicleId{truth};
  t.points_world = {Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), 1.0f)};
  return t;
}

Trajectory straight_east(Time now) {  // 10 m/s along +x from the origin, waypoints every second
  Trajectory t;
  for (int k = 0; k <= 8; ++k) t.waypoints.push_back({{10.0 * k, 0, 0}, now + Time::from_seconds(k), 10.0});
  return t;
}

AttackConfig config(AttackKind kind) {
  AttackConfig c;
  c.kind = kind;
  c.senders = {"occluder"};
  return c;
}

TEST(AttackForge, PhantomPosesAlongTheEgosRoute) {
  AttackConfig c = config(AttackKind::kPhantom);
  c.phantoms = 3;
  c.phantom_ahead_m = 25;
  c.phantom_spacing_m = 10;
  const Time now = Time::from_seconds(2.0);
  const auto poses = phantom_poses(straight_east(Time::from_seconds(1.5)), now, c);  // ego at x = 5 at now
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_NEAR(poses[0].x_m, 30, 1e-9);
  EXPECT_NEAR(poses[1].x_m, 40, 1e-9);
  EXPECT_NEAR(poses[2].x_m, 50, 1e-9);
  EXPECT_NEAR(poses[2].heading_rad, 0, 1e-12);
  c.phantom_ahead_m = 79;  // the route ends at x = 80
  EXPECT_EQ(phantom_poses(straight_east(Time::from_seconds(1.5)), now, c).size(), 0u);
}

TEST(AttackForge, PhantomIsACarWithPointsAndNoTruth) {
  const AttackConfig c = config(AttackKind::kPhantom);
  const perception::Track p = phantom_track({30, 2, 0.5}, 1, 0.0, Time::from_seconds(1), c);
  EXPECT_EQ(p.id.value, kPhantomTrackBase + 1);
  EXPECT_FALSE(p.truth_vehicle.valid());
  const OrientedBox2 fitted = perception::fit_box(p.points_world);
  EXPECT_NEAR((fitted.center - Eigen::Vector2d(30, 2)).norm(), 0, 0.15);
  EXPECT_NEAR(std::max(fitted.length_m, fitted.width_m), c.phantom_length_m, 0.3);
  EXPECT_EQ(p.payload_bytes, static_cast<std::int64_t>(p.points_world.size()) * perception::kBytesPerPoint);
}

TEST(AttackForge, EachKindOnTheColliderOnly) {
  const std::vector<perception::Track> real = {track(1, 20, 0, {0, 0}, 5), track(2, 40, 10, {0, -8}, 9)};  // 9: collider
  const VehicleId collider{9};
  const Eigen::Vector2d ego(0, 0);
  const std::vector<Pose2> phantoms = {{30, 0, 0}};
  const Time now = Time::from_seconds(1);

  const ForgedTracks ph = forge_tracks(real, config(AttackKind::kPhantom), collider, ego, phantoms, 0.0, now);
  ASSERT_EQ(ph.tracks.size(), 3u);
  EXPECT_EQ(ph.forged, (std::vector<bool>{false, false, true}));

  const ForgedTracks wh = forge_tracks(real, config(AttackKind::kWithhold), collider, ego, phantoms, 0.0, now);
  ASSERT_EQ(wh.tracks.size(), 1u);
  EXPECT_EQ(wh.tracks[0].id.value, 1);

  AttackConfig shift = config(AttackKind::kShift);
  shift.shift_m = 6;
  const ForgedTracks sh = forge_tracks(real, shift, collider, ego, phantoms, 0.0, now);
  ASSERT_EQ(sh.tracks.size(), 2u);
  EXPECT_EQ(sh.forged, (std::vector<bool>{false, true}));
  EXPECT_EQ(sh.tracks[0].box.center, real[0].box.center);
  // A mover goes back along its velocity: it seems to arrive later.
  EXPECT_NEAR((sh.tracks[1].box.center - Eigen::Vector2d(40, 16)).norm(), 0, 1e-9);
  EXPECT_NEAR(sh.tracks[1].points_world[0].y(), 16.0f, 1e-4);

  shift.target_all = true;  // a static object goes away from the ego
  const ForgedTracks all = forge_tracks(real, shift, collider, ego, phantoms, 0.0, now);
  EXPECT_NEAR((all.tracks[0].box.center - Eigen::Vector2d(26, 0)).norm(), 0, 1e-9);
}

}  // namespace
}  // namespace autocast::sim
