# AutoCast scheduling (§4.2.2): problem value types, greedy / FPTAS / optimal / agnostic schedulers,
# evaluation under the channel. Depends on core only. (The instance generator and the scheduler study
# live in tools/studies.)
add_library(autocast_scheduler
  problem.cc
  knapsack.cc
  algorithms.cc
  evaluate.cc
  registry.cc)
target_link_libraries(autocast_scheduler PUBLIC autocast_core)

autocast_test(autocast_scheduler_tests
  SOURCES test/problem_test.cc test/knapsack_test.cc test/algorithms_test.cc test/registry_test.cc
  LIBS autocast_scheduler
  LABELS unit)

# docs/extending.md's "random-k" walk-through, built from the guide itself: its code blocks are
# extracted and its registration line added to a copy of registry.cc (scheduler/test/extract_guide.py),
# then compiled with the other scheduler sources and run, so the guide cannot drift from the API.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(GUIDE_OUT ${CMAKE_CURRENT_BINARY_DIR}/extending_guide)
set(GUIDE_FILES ${GUIDE_OUT}/scheduler/random_k.cc ${GUIDE_OUT}/scheduler/test/random_k_test.cc ${GUIDE_OUT}/scheduler/registry.cc)
add_custom_command(
  OUTPUT ${GUIDE_FILES} ${GUIDE_OUT}/scheduler/random_k.h
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test/extract_guide.py ${PROJECT_SOURCE_DIR}/docs/extending.md
          ${PROJECT_SOURCE_DIR} ${GUIDE_OUT}
  DEPENDS ${PROJECT_SOURCE_DIR}/docs/extending.md ${CMAKE_CURRENT_SOURCE_DIR}/registry.cc ${CMAKE_CURRENT_SOURCE_DIR}/test/extract_guide.py
  COMMENT "docs/extending.md: extracting the random-k example")
autocast_test(autocast_extending_guide_tests
  SOURCES ${GUIDE_FILES} problem.cc knapsack.cc algorithms.cc evaluate.cc
  LIBS autocast_core
  LABELS unit)
target_include_directories(autocast_extending_guide_tests BEFORE PRIVATE ${GUIDE_OUT})
