#include "scheduler/problem.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace autocast::scheduler {
namespace {

SchedulingProblem two_vehicles() {
  SchedulingProblem p;
  p.vehicles = {VehicleId{0}, VehicleId{1}};
  p.p = {0.0, 0.9, 0.8, 0.0};
  p.objects = {SchedObject{0, ObjectId{5}, 100, {Interest{1, 2.0}}}, SchedObject{1, ObjectId{6}, 300, {Interest{0, 1.0}}}};
  p.frames = {Frame{400, Time::from_ms(50)}, Frame{400, Time::from_ms(50)}};
  return p;
}

TEST(Problem, ValidProblemPasses) { EXPECT_TRUE(two_vehicles().validate().ok()); }

struct BadCase {
  const char* name;
  void (*mutate)(SchedulingProblem&);
  const char* expected_in_message;
};

TEST(Problem, BadInputIsAClearError) {
  const BadCase cases[] = {
      {"negative size", [](SchedulingProblem& p) { p.objects[0].size_bytes = -5; }, "objects[0].size_bytes = -5"},
      {"zero size", [](SchedulingProblem& p) { p.objects[1].size_bytes = 0; }, "objects[1].size_bytes = 0"},
      {"p above 1", [](SchedulingProblem& p) { p.p[1] = 1.5; }, "p[0][1] = 1.5"},
      {"p negative", [](SchedulingProblem& p) { p.p[2] = -0.1; }, "p[1][0] = -0.1"},
      {"p NaN", [](SchedulingProblem& p) { p.p[1] = std::numeric_limits<double>::quiet_NaN(); }, "p[0][1] = nan"},
      {"zero frames", [](SchedulingProblem& p) { p.frames.clear(); }, "zero frames"},
      {"zero capacity", [](SchedulingProblem& p) { p.frames[1].capacity_bytes = 0; }, "frames[1].capacity_bytes = 0"},
      {"NaN reward", [](SchedulingProblem& p) { p.objects[0].interests[0].reward = std::nan(""); }, "reward for receiver 1 = nan"},
      {"negative reward", [](SchedulingProblem& p) { p.objects[0].interests[0].reward = -1; }, "reward for receiver 1 = -1"},
      {"owner out of range", [](SchedulingProblem& p) { p.objects[0].owner = 7; }, "objects[0].owner = 7"},
      {"self interest", [](SchedulingProblem& p) { p.objects[0].interests[0].receiver = 0; }, "is the owner"},
      {"p wrong size", [](SchedulingProblem& p) { p.p.pop_back(); }, "p has 3 entries"},
      {"no vehicles", [](SchedulingProblem& p) { p.vehicles.clear(); }, "no vehicles"},
  };
  for (const BadCase& c : cases) {
    SchedulingProblem p = two_vehicles();
    c.mutate(p);
    const Status st = p.validate();
    ASSERT_FALSE(st.ok()) << c.name;
    EXPECT_NE(st.error().message.find(c.expected_in_message), std::string::npos) << c.name << ": " << st.error().message;
  }
}

TEST(Problem, FramesFromBandwidth) {
  // 7.2 Mbps x 100 ms = 90,000 bytes per interval (autocast-facts.md: ~720 kbit).
  auto one = make_frames(7.2e6, Time::from_ms(100), 1);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->at(0).capacity_bytes, 90000);
  auto four = make_frames(7.2e6, Time::from_ms(100), 4);
  ASSERT_TRUE(four.ok());
  ASSERT_EQ(four->size(), 4u);
  EXPECT_EQ(four->at(3).capacity_bytes, 22500);
  EXPECT_EQ(four->at(3).duration, Time::from_ms(25));
  EXPECT_FALSE(make_frames(7.2e6, Time::from_ms(100), 0).ok());
  EXPECT_FALSE(make_frames(-1.0, Time::from_ms(100), 2).ok());
  EXPECT_FALSE(make_frames(7.2e6, Time{}, 2).ok());
}

TEST(Problem, RewardsAndTiming) {
  const SchedulingProblem p = two_vehicles();
  EXPECT_DOUBLE_EQ(p.expected_value(0), 2.0 * 0.9);
  EXPECT_DOUBLE_EQ(p.reward(0, 1), 2.0);
  EXPECT_DOUBLE_EQ(p.reward(0, 0), 0.0);
  Schedule s;
  s.frames = {{ScheduledTx{1, 1}}, {ScheduledTx{0, 0}}};
  fill_rewards(p, s);
  EXPECT_DOUBLE_EQ(s.expected_reward, 1.8 + 0.8);
  EXPECT_DOUBLE_EQ(s.scheduled_reward, 3.0);
  EXPECT_EQ(s.objects_sent, 2);
  ASSERT_TRUE(check_schedule(p, s).ok());
  const auto t = schedule_timing(p, s);
  ASSERT_EQ(t.size(), 2u);
  // 300 of 400 bytes of a 50 ms frame: 37.5 ms; second frame starts at 50 ms, 100/400 of 50 ms more.
  EXPECT_EQ(t[0].end, Time::from_us(37500));
  EXPECT_EQ(t[1].end, Time::from_us(62500));
}

TEST(Problem, CheckScheduleCatchesViolations) {
  const SchedulingProblem p = two_vehicles();
  Schedule twice;
  twice.frames = {{ScheduledTx{0, 0}}, {ScheduledTx{0, 0}}};
  EXPECT_FALSE(check_schedule(p, twice).ok());
  Schedule wrong_sender;
  wrong_sender.frames = {{ScheduledTx{1, 0}}, {}};
  EXPECT_FALSE(check_schedule(p, wrong_sender).ok());
  SchedulingProblem small = p;
  small.frames[0].capacity_bytes = 350;
  Schedule over;
  over.frames = {{ScheduledTx{0, 0}, ScheduledTx{1, 1}}, {}};
  EXPECT_FALSE(check_schedule(small, over).ok());
  EXPECT_TRUE(check_schedule(p, over).ok());
  Schedule frames_mismatch;
  frames_mismatch.frames = {{}};
  EXPECT_FALSE(check_schedule(p, frames_mismatch).ok());
}

}  // namespace
}  // namespace autocast::scheduler
