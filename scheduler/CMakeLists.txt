# AutoCast scheduling (§4.2.2): problem value types, greedy / FPTAS / optimal / agnostic schedulers,
# evaluation under the channel, and the intersection instance generator. Depends on core only.
add_library(autocast_scheduler
  problem.cc
  knapsack.cc
  algorithms.cc
  evaluate.cc
  generator.cc
  sweep.cc)
target_link_libraries(autocast_scheduler PUBLIC autocast_core)

autocast_test(autocast_scheduler_tests
  SOURCES test/problem_test.cc test/knapsack_test.cc test/algorithms_test.cc test/generator_test.cc test/sweep_test.cc
  LIBS autocast_scheduler
  LABELS unit)
