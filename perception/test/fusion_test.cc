#include "perception/fusion.h"

#include <gtest/gtest.h>

#include "sim/core/rng.h"

namespace autocast::perception {
namespace {

TEST(Fusion, TransformRoundTrip) {
  RngStream rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Isometry3d ts = make_pose3(rng.uniform(-200, 200), rng.uniform(-200, 200), rng.uniform(0, 5), rng.uniform(-kPi, kPi));
    const Eigen::Isometry3d tr = make_pose3(rng.uniform(-200, 200), rng.uniform(-200, 200), rng.uniform(0, 5), rng.uniform(-kPi, kPi));
    std::vector<Eigen::Vector3f> vs;
    for (int i = 0; i < 20; ++i)
      vs.emplace_back(static_cast<float>(rng.uniform(-50, 50)), static_cast<float>(rng.uniform(-50, 50)), static_cast<float>(rng.uniform(-2, 2)));
    const auto vr = transform_points(vs, ts, tr);
    const auto back = transform_points(vr, tr, ts);
    for (std::size_t i = 0; i < vs.size(); ++i) {
      EXPECT_LT((back[i] - vs[i]).norm(), 1e-4f);
      // Both express the same map point: T_s V_s == T_r V_r (float storage: 1e-4 m at 300 m).
      EXPECT_LT(((ts * vs[i].cast<double>()) - (tr * vr[i].cast<double>())).norm(), 1e-4);
    }
  }
}

Track track_at(int id, const Eigen::Vector2d& c, int npts = 30) {
  Track t;
  t.id = TrackId{id};
  for (int i = 0; i < npts; ++i)
    t.points_world.emplace_back(static_cast<float>(c.x() + (i % 6) * 0.4 - 1.0), static_cast<float>(c.y() + (i / 6) * 0.2 - 0.4), 1.0f);
  t.box = OrientedBox2{c, 2.0, 0.8, 0};
  t.payload_bytes = npts * kBytesPerPoint;
  return t;
}

TEST(Fusion, MergesWithSenderAgeAndDropsDuplicates) {
  const Eigen::Isometry3d ts = make_pose3(50, 10, 1.8, 2.0), tr = make_pose3(0, 0, 1.8, 0.3);
  const Track seen_by_both = track_at(4, {25, 5});
  const Track hidden = track_at(7, {60, -20});
  const std::vector<SharedObject> rx = {make_shared(seen_by_both, VehicleId{3}, ts, Time::from_ms(900)),
                                        make_shared(hidden, VehicleId{3}, ts, Time::from_ms(900))};
  EXPECT_EQ(rx[1].payload_bytes, 30 * 24);
  std::vector<Track> own = {track_at(0, {25.2, 5.1})};
  OccupancyGrid grid;
  grid.cell_m = 0.5;
  grid.size = 400;
  grid.origin = {-100, -100};
  grid.cells.assign(400 * 400, CellState::kUnknown);
  const FusedView v = fuse(own, rx, tr, Time::from_ms(1000), &grid);
  ASSERT_EQ(v.tracks.size(), 2u);
  EXPECT_FALSE(v.tracks[0].shared);
  const Track& s = v.tracks[1];
  EXPECT_TRUE(s.shared);
  EXPECT_EQ(s.sender, VehicleId{3});
  EXPECT_EQ(s.age, Time::from_ms(100));
  EXPECT_EQ(s.id, TrackId{4'000'007});
  EXPECT_LT((s.box.center - Eigen::Vector2d(60, -20)).norm(), 0.3);
  ASSERT_EQ(v.points_receiver[1].size(), hidden.points_world.size());
  for (std::size_t i = 0; i < hidden.points_world.size(); ++i)
    EXPECT_LT(((tr * v.points_receiver[1][i].cast<double>()) - hidden.points_world[i].cast<double>()).norm(), 1e-4);
  int c, r;
  ASSERT_TRUE(grid.index({60, -20}, c, r));
  EXPECT_EQ(grid.at(c, r), CellState::kObject);
}

// A received object lying on an own track is that object even when their centres are far apart: the
// ego sees a parked truck's rear 4 m (box centre there), a passing car sends a piece of its side.
TEST(Fusion, AReceivedPartOfAnOwnObjectIsADuplicate) {
  const Eigen::Isometry3d ts = make_pose3(60, 10, 1.8, kPi), tr = make_pose3(0, 0, 1.8, 0);
  Track own;
  own.id = TrackId{0};
  own.box = OrientedBox2{{42.0, -1.8}, 4.0, 2.5, 0};
  Track side = track_at(5, {43.5, -0.9});  // 2.0 x 0.8 m of the truck's side, 1.75 m away
  side.box.center = {43.5, -0.9};
  ASSERT_GT((side.box.center - own.box.center).norm(), FusionConfig{}.duplicate_gate_m);
  const std::vector<SharedObject> rx = {make_shared(side, VehicleId{2}, ts, Time::from_ms(900))};
  // Apart from the truck's box the same object is a new one.
  EXPECT_EQ(fuse({}, rx, tr, Time::from_ms(1000)).tracks.size(), 1u);
  const FusedView v = fuse({own}, rx, tr, Time::from_ms(1000));
  ASSERT_EQ(v.tracks.size(), 1u);
  EXPECT_FALSE(v.tracks[0].shared);
  // A received car beside the truck, not touching it, stays.
  const Track beside = track_at(6, {43.5, 1.8});
  EXPECT_EQ(fuse({own}, std::vector<SharedObject>{make_shared(beside, VehicleId{2}, ts, Time::from_ms(900))}, tr,
                 Time::from_ms(1000)).tracks.size(), 2u);
}

}  // namespace
}  // namespace autocast::perception
