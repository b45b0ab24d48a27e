#include "sim/core/event_queue.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace autocast {
namespace {

TEST(EventQueue, OrdersByTimeThenPriorityThenInsertion) {
  EventQueue q;
  std::vector<std::string> log;
  q.schedule(Time::from_ms(20), 0, [&] { log.push_back("t20"); });
  q.schedule(Time::from_ms(10), 5, [&] { log.push_back("t10p5-first"); });
  q.schedule(Time::from_ms(10), 1, [&] { log.push_back("t10p1"); });
  q.schedule(Time::from_ms(10), 5, [&] { log.push_back("t10p5-second"); });
  q.schedule(Time::from_ms(10), 5, [&] { log.push_back("t10p5-third"); });
  while (q.run_next()) {}
  EXPECT_EQ(log, (std::vector<std::string>{"t10p1", "t10p5-first", "t10p5-second", "t10p5-third", "t20"}));
}

TEST(EventQueue, HandlersMayScheduleAtTheSameTime) {
  EventQueue q;
  std::vector<int> log;
  q.schedule(Time::from_ms(1), 0, [&] {
    log.push_back(1);
    q.schedule(Time::from_ms(1), 0, [&] { log.push_back(3); });
  });
  q.schedule(Time::from_ms(1), 0, [&] { log.push_back(2); });
  q.run_until(Time::from_ms(5));
  EXPECT_EQ(log, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(q.now(), Time::from_ms(5));
}

TEST(EventQueue, RunUntilStopsAtBoundary) {
  EventQueue q;
  int ran = 0;
  q.schedule(Time::from_ms(100), 0, [&] { ++ran; });
  q.schedule(Time::from_ms(101), 0, [&] { ++ran; });
  q.run_until(Time::from_ms(100));
  EXPECT_EQ(ran, 1);
  EXPECT_EQ(q.size(), 1u);
}

TEST(Time, SecondsRoundTrip) {
  EXPECT_EQ(Time::from_seconds(0.1).ns, 100'000'000);
  EXPECT_EQ(Time::from_seconds(0.02).ns, 20'000'000);
  EXPECT_DOUBLE_EQ(Time::from_ms(1500).seconds(), 1.5);
}

}  // namespace
}  // namespace autocast
