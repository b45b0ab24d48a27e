// The scheduler registry (scheduler/registry.h): every built-in is there under its parse name and
// schedules exactly as run_scheduler does; unknown names are an error that lists the registered ones.
#include "scheduler/registry.h"

#include <gtest/gtest.h>

#include <set>

namespace autocast::scheduler {
namespace {

// Two cars that hear each other with p = 0.9, two frames of 2000 B, five objects of 600-1000 B.
SchedulingProblem two_cars() {
  SchedulingProblem p;
  p.vehicles = {VehicleId{0}, VehicleId{1}};
  p.p = {0.0, 0.9, 0.9, 0.0};
  p.frames = {Frame{2000, Time::from_ms(25)}, Frame{2000, Time::from_ms(25)}};
  for (int k = 0; k < 5; ++k) p.objects.push_back({k % 2, ObjectId{k}, 600 + 100 * k, {{1 - k % 2, 0.2 * (k + 1)}}});
  return p;
}

TEST(SchedulerRegistry, HoldsTheBuiltinsUnderTheirNamesAndSchedulesAsRunScheduler) {
  std::set<std::string> names;
  for (const Algorithm a : kAllAlgorithms) {
    auto e = find_scheduler(algorithm_name(a));
    ASSERT_TRUE(e.ok()) << algorithm_name(a);
    EXPECT_EQ((*e)->name, algorithm_name(a));
    EXPECT_FALSE((*e)->doc.empty());
    const SchedulerOptions opt{{}, {}, 9};
    auto via_registry = (*e)->schedule(two_cars(), opt);
    auto direct = run_scheduler(a, two_cars(), opt);
    ASSERT_TRUE(via_registry.ok() && direct.ok());
    EXPECT_EQ(via_registry->frames, direct->frames);
    names.insert(std::string((*e)->name));
  }
  EXPECT_EQ(scheduler_names().size(), registered_schedulers().size());
  EXPECT_EQ(names.size(), kAllAlgorithms.size());
}

TEST(SchedulerRegistry, UnknownNameListsTheRegisteredOnes) {
  auto e = find_scheduler("telepathy");
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().message, "scheduler 'telepathy': expected one of greedy, fptas, optimal, agnostic, round_robin");
}

}  // namespace
}  // namespace autocast::scheduler
