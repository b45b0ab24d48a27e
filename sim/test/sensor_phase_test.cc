// Unsynchronised LiDARs (lidar.phase = random): each vehicle's frames run on its own phase, every
// frame is an event of its own, shared objects carry their own capture time into the ego's fusion,
// and the run stays deterministic. With lidar.phase = aligned every frame is on the decision grid.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "sim/cooperation.h"
#include "sim/run.h"

namespace autocast::sim {
namespace {

struct Stepped {
  std::vector<ScenarioRun::SensorFrame> frames;
  std::vector<CooperationFrame> views;  // one per decision interval
};

Stepped step_through(const std::vector<std::string>& sets) {
  auto sc = scenarios::load_scenario("red_light", sets);
  EXPECT_TRUE(sc.ok()) << sc.error().message;
  auto run = ScenarioRun::start(*sc);
  EXPECT_TRUE(run.ok()) << run.error().message;
  Stepped out;
  while (!(*run)->finished()) {
    EXPECT_TRUE((*run)->step().ok());
    const CooperationFrame f = (*run)->frame();
    if (out.views.empty() || out.views.back().time != f.time) out.views.push_back(f);
  }
  out.frames = (*run)->sensor_frames();
  return out;
}

const std::vector<std::string> kRandom = {"mode=autocast", "lidar.phase=random", "timeout_s=6"};

TEST(SensorPhase, RandomPhasesGiveFramesAtDistinctTimesAPeriodApart) {
  const Stepped s = step_through(kRandom);
  std::map<std::string, std::vector<Time>> by_vehicle;
  for (const auto& f : s.frames) by_vehicle[f.vehicle].push_back(f.at);
  ASSERT_GE(by_vehicle.size(), 3u);
  std::set<std::int64_t> offsets;  // phase within the 100 ms period, after the first frame
  for (const auto& [name, times] : by_vehicle) {
    ASSERT_GE(times.size(), 20u) << name;
    for (std::size_t k = 2; k < times.size(); ++k) EXPECT_EQ((times[k] - times[k - 1]).ns, Time::from_ms(100).ns) << name;
    offsets.insert(times[1].ns % Time::from_ms(100).ns);
  }
  EXPECT_EQ(offsets.size(), by_vehicle.size()) << "every vehicle on its own phase";
  // A frame scans the traffic of the latest step: captured <= at, less than one 20 ms step before.
  for (const auto& f : s.frames) {
    EXPECT_LE(f.captured, f.at);
    EXPECT_LT((f.at - f.captured).ns, Time::from_ms(20).ns);
  }
}

TEST(SensorPhase, FusedObjectsCarryTheirOwnCaptureTime) {
  const Stepped s = step_through(kRandom);
  std::map<std::string, std::set<std::int64_t>> captured;  // vehicle -> capture times
  for (const auto& f : s.frames) captured[f.vehicle].insert(f.captured.ns);
  int received = 0, off_grid = 0;
  for (const auto& v : s.views)
    for (const auto& agent : v.agents)
      for (const auto& obj : agent.received) {
        ++received;
        const std::int64_t at = v.time.ns - Time::from_seconds(obj.age_s).ns;
        EXPECT_TRUE(captured[obj.sender].contains(at)) << obj.sender << " at " << at;
        if (at % Time::from_ms(100).ns != 0) ++off_grid;
      }
  EXPECT_GT(received, 0);
  EXPECT_GT(off_grid, 0) << "objects captured between decision intervals";
}

TEST(SensorPhase, AlignedFramesAreOnTheDecisionGrid) {
  const Stepped s = step_through({"mode=autocast", "timeout_s=3"});
  ASSERT_FALSE(s.frames.empty());
  for (const auto& f : s.frames) {
    if (f.at == Time::from_ms(20)) continue;  // every sensor's first frame comes with the first step
    EXPECT_EQ(f.at.ns % Time::from_ms(100).ns, 0) << f.vehicle;
    EXPECT_EQ(f.at, f.captured);
  }
  for (const auto& v : s.views)
    for (const auto& agent : v.agents)
      for (const auto& obj : agent.received) EXPECT_EQ(Time::from_seconds(obj.age_s).ns % Time::from_ms(100).ns, 0);
}

TEST(SensorPhase, RandomPhaseSameSeedSameRows) {
  auto sc = scenarios::load_scenario("red_light", kRandom);
  ASSERT_TRUE(sc.ok());
  auto a = run_scenario(*sc), b = run_scenario(*sc);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->result, b->result);
  EXPECT_EQ(a->deliveries, b->deliveries);
  EXPECT_EQ(a->series, b->series);
  auto other = scenarios::load_scenario("red_light", {"mode=autocast", "lidar.phase=random", "timeout_s=6", "seed=2"});
  ASSERT_TRUE(other.ok());
  auto c = run_scenario(*other);
  ASSERT_TRUE(c.ok());
  EXPECT_NE(a->deliveries, c->deliveries) << "another seed, other phases";
}

}  // namespace
}  // namespace autocast::sim
