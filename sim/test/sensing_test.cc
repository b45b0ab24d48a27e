// The sensing stage's steady-velocity filter (keep_steady_velocities): what counts as moving.
#include <gtest/gtest.h>

#include "planner/test/fixtures.h"
#include "sim/sensing.h"

namespace autocast::sim {
namespace {

using planner::testing::make_track;

const SteadyVelocity kSteady{4, 0.5, 0.5};

// A track of `hits` frames at x moving at vx m/s (velocity sigma sqrt(2) m/s: identity covariance).
perception::Track moving(int id, double x, double vx, int hits, Time t) {
  perception::Track tr = make_track(id, {x, 0}, 4.5, 1.8, 0, {vx, 0}, t);
  tr.hits = hits;
  return tr;
}

TEST(KeepSteadyVelocities, KeepsATrackThatCoveredWhatItsVelocityImplies) {
  FirstSeen first;
  std::vector<perception::Track> tracks{moving(1, 0.0, 10.0, 5, Time{})};
  keep_steady_velocities(tracks, first, Time{}, kSteady);
  EXPECT_DOUBLE_EQ(tracks[0].velocity_mps.x(), 10.0);  // first sight: nothing implied yet
  ASSERT_TRUE(first.contains(1));
  EXPECT_EQ(first.at(1).first, Time{});
  // 1 s later it is 10 m on: covered 10 m of the 10 m implied.
  tracks = {moving(1, 10.0, 10.0, 6, Time::from_seconds(1))};
  keep_steady_velocities(tracks, first, Time::from_seconds(1), kSteady);
  EXPECT_DOUBLE_EQ(tracks[0].velocity_mps.x(), 10.0);
  EXPECT_EQ(first.at(1).first, Time{});  // first sighting kept
  // 6 m of 10 m implied is still >= covered_ratio 0.5.
  tracks = {moving(1, 6.0, 10.0, 6, Time::from_seconds(1))};
  first = {{1, {Time{}, Eigen::Vector2d(0, 0)}}};
  keep_steady_velocities(tracks, first, Time::from_seconds(1), kSteady);
  EXPECT_DOUBLE_EQ(tracks[0].velocity_mps.x(), 10.0);
}

TEST(KeepSteadyVelocities, ZeroesBeforeMinHits) {
  FirstSeen first;
  std::vector<perception::Track> tracks{moving(1, 0.0, 10.0, 3, Time{})};
  keep_steady_velocities(tracks, first, Time{}, kSteady);
  EXPECT_EQ(tracks[0].velocity_mps, Eigen::Vector2d::Zero());
  tracks = {moving(1, 0.0, 10.0, 4, Time{})};  // at min_hits it counts
  keep_steady_velocities(tracks, first, Time{}, kSteady);
  EXPECT_DOUBLE_EQ(tracks[0].velocity_mps.x(), 10.0);
}

TEST(KeepSteadyVelocities, ZeroesWhenSigmaIsTooLarge) {
  FirstSeen first;
  std::vector<perception::Track> tracks{moving(1, 0.0, 10.0, 5, Time{})};
  // sigma = sqrt(13 + 13) = 5.1 > 0.5 * 10.
  tracks[0].covariance(2, 2) = tracks[0].covariance(3, 3) = 13.0;
  keep_steady_velocities(tracks, first, Time{}, kSteady);
  EXPECT_EQ(tracks[0].velocity_mps, Eigen::Vector2d::Zero());
  // sigma = sqrt(12 + 12) = 4.9 <= 5: kept.
  tracks = {moving(1, 0.0, 10.0, 5, Time{})};
  tracks[0].covariance(2, 2) = tracks[0].covariance(3, 3) = 12.0;
  keep_steady_velocities(tracks, first, Time{}, kSteady);
  EXPECT_DOUBLE_EQ(tracks[0].velocity_mps.x(), 10.0);
}

TEST(KeepSteadyVelocities, ZeroesAPhantomVelocityThatCoveredTooLittle) {
  // A parked truck's fragments: the centre jitters 2 m while the velocity claims 10 m/s for 1 s.
  FirstSeen first{{1, {Time{}, Eigen::Vector2d(0, 0)}}};
  std::vector<perception::Track> tracks{moving(1, 2.0, 10.0, 8, Time::from_seconds(1))};
  keep_steady_velocities(tracks, first, Time::from_seconds(1), kSteady);
  EXPECT_EQ(tracks[0].velocity_mps, Eigen::Vector2d::Zero());
  EXPECT_DOUBLE_EQ(tracks[0].box.center.x(), 2.0);  // only the velocity changes
  // A stationary track stays at zero, whatever else.
  tracks = {moving(2, 5.0, 0.0, 8, Time::from_seconds(1))};
  keep_steady_velocities(tracks, first, Time::from_seconds(1), kSteady);
  EXPECT_EQ(tracks[0].velocity_mps, Eigen::Vector2d::Zero());
}

TEST(KeepSteadyVelocities, ForgetsTracksNoLongerLive) {
  FirstSeen first{{1, {Time{}, Eigen::Vector2d(0, 0)}}, {2, {Time{}, Eigen::Vector2d(5, 0)}}};
  std::vector<perception::Track> tracks{moving(2, 5.0, 0.0, 5, Time::from_ms(100)), moving(3, 9.0, 0.0, 5, Time::from_ms(100))};
  keep_steady_velocities(tracks, first, Time::from_ms(100), kSteady);
  EXPECT_FALSE(first.contains(1));
  ASSERT_TRUE(first.contains(2));
  EXPECT_EQ(first.at(2).first, Time{});
  ASSERT_TRUE(first.contains(3));
  EXPECT_EQ(first.at(3).first, Time::from_ms(100));
  EXPECT_EQ(first.at(3).second, Eigen::Vector2d(9, 0));
}

}  // namespace
}  // namespace autocast::sim
