add_library(autocast_scenarios params.cc scenario.cc sweep.cc)
target_link_libraries(autocast_scenarios PUBLIC autocast_core PRIVATE tomlplusplus::tomlplusplus)
target_compile_definitions(autocast_scenarios PRIVATE AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

autocast_test(autocast_scenarios_tests
  SOURCES test/params_test.cc test/scenario_test.cc test/sweep_test.cc
  LIBS autocast_scenarios
  LABELS unit)
target_compile_definitions(autocast_scenarios_tests PRIVATE AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
