# AutoCast scheduling (§4.2.2): problem value types, greedy / FPTAS / optimal / agnostic schedulers,
# evaluation under the channel. Depends on core only. (The instance generator and the scheduler study
# live in tools/studies.)
add_library(autocast_scheduler
  problem.cc
  knapsack.cc
  algorithms.cc
  evaluate.cc)
target_link_libraries(autocast_scheduler PUBLIC autocast_core)

autocast_test(autocast_scheduler_tests
  SOURCES test/problem_test.cc test/knapsack_test.cc test/algorithms_test.cc
  LIBS autocast_scheduler
  LABELS unit)
