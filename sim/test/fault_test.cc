// Fault injection (fault.*): each fault degrades the AutoCast planes the way it says, and a run
// under it still completes with an outcome. Red light, AutoCast, 30 km/h, delta 0, first 6 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "sim/cooperation.h"
#include "sim/run.h"

namespace autocast::sim {
namespace {

RunOutput run(const std::vector<std::string>& extra) {
  // The 8 s approach these figures were worked out on (the scenario's default is 12 s).
  std::vector<std::string> sets = {"mode=autocast", "delta_s=0", "ego_lead_s=8", "timeout_s=6"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  auto sc = scenarios::load_scenario("red_light", sets);
  EXPECT_TRUE(sc.ok()) << sc.error().message;
  auto out = run_scenario(*sc);
  EXPECT_TRUE(out.ok()) << out.error().message;
  return out.ok() ? std::move(*out) : RunOutput{};
}

int delivered(const RunOutput& o, double from_s = -1, double to_s = 1e9) {
  int n = 0;
  for (const auto& d : o.deliveries) n += d.delivered && d.t_s >= from_s && d.t_s < to_s;
  return n;
}

TEST(Faults, NoneByDefaultSameRowsAsExplicitZeros) {
  const RunOutput plain = run({});
  const RunOutput zeros = run({"fault.control_loss=0", "fault.schedule_loss=0", "fault.lidar_failure=0", "fault.pose_sigma_m=0"});
  EXPECT_EQ(plain.result, zeros.result);
  EXPECT_EQ(plain.deliveries, zeros.deliveries);
  EXPECT_GT(delivered(plain), 20);
}

TEST(Faults, ControlLossStarvesTheRsu) {
  const RunOutput all = run({"fault.control_loss=1"});
  EXPECT_TRUE(all.schedules.empty()) << "the RSU heard no object map";
  // Half lost: the RSU schedules from the last maps it heard (staler, so not necessarily fewer
  // objects); the run goes on, sharing still works, and behaviour differs from the loss-free run.
  const RunOutput half = run({"fault.control_loss=0.5"});
  EXPECT_GT(delivered(half), 0);
  EXPECT_NE(half.result.fingerprint, run({}).result.fingerprint);
}

TEST(Faults, LostSchedulesSilenceTheSenders) {
  const RunOutput o = run({"fault.schedule_loss=1"});
  EXPECT_FALSE(o.schedules.empty()) << "the RSU still schedules";
  EXPECT_EQ(delivered(o), 0) << "but nobody has the schedule to send by";
}

TEST(Faults, RsuOutageWindowSharesNothingInsideIt) {
  const RunOutput o = run({"fault.rsu_down_s=1:3"});
  EXPECT_EQ(delivered(o, 1.0, 3.0), 0);
  EXPECT_GT(delivered(o, 0.0, 1.0), 0);
  EXPECT_GT(delivered(o, 3.0), 0);
  for (const auto& s : o.schedules) EXPECT_FALSE(s.t_s >= 1.0 && s.t_s < 3.0) << s.t_s;
}

TEST(Faults, DeadLidarsShareNothing) {
  const RunOutput o = run({"fault.lidar_failure=1"});
  // The ego's LiDAR never fails (it shares with the collider, whose announced route crosses its own).
  for (const auto& s : o.schedules)
    if (s.sender != "ego") ADD_FAILURE() << "a dead LiDAR's vehicle " << s.sender << " was scheduled";
  EXPECT_FALSE(o.result.aware_shared_s.has_value());
  EXPECT_TRUE(run({}).result.aware_shared_s.has_value()) << "without the fault the ego hears of the collider";
}

// Received objects (the ego's view at each decision interval) with and without a sender pose error.
std::vector<OrientedBox2> received_boxes(const std::vector<std::string>& extra) {
  std::vector<std::string> sets = {"mode=autocast", "delta_s=0", "ego_lead_s=8", "timeout_s=3"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  auto sc = scenarios::load_scenario("red_light", sets);
  EXPECT_TRUE(sc.ok());
  auto r = ScenarioRun::start(*sc);
  EXPECT_TRUE(r.ok());
  std::vector<OrientedBox2> boxes;
  while (!(*r)->finished()) {
    EXPECT_TRUE((*r)->step().ok());
    if ((*r)->world().time != Time::from_seconds(2.0)) continue;
    for (const auto& a : (*r)->frame().agents)
      for (const auto& obj : a.received) boxes.push_back(obj.box);
  }
  return boxes;
}

TEST(Faults, PoseErrorDisplacesSharedObjects) {
  const auto plain = received_boxes({}), off = received_boxes({"fault.pose_sigma_m=3", "fault.yaw_sigma_deg=5"});
  ASSERT_FALSE(plain.empty());
  ASSERT_EQ(plain.size(), off.size());
  double moved = 0;
  for (std::size_t k = 0; k < plain.size(); ++k) moved = std::max(moved, (plain[k].center - off[k].center).norm());
  EXPECT_GT(moved, 0.5) << "sigma 3 m: received objects land elsewhere";
}

}  // namespace
}  // namespace autocast::sim
