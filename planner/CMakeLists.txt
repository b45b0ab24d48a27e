# Planner: drivable grid, A* path, speed profile, conflict prediction, controller, agents.
# Depends on autocast_core and perception's header-only value types (perception/types.h) only.
add_library(autocast_planner
  reference_path.cc
  grid.cc
  path_search.cc
  speed_profile.cc
  conflict.cc
  planner.cc
  controller.cc
  agent.cc
  arrival_sync.cc)
target_link_libraries(autocast_planner PUBLIC autocast_core)

autocast_test(autocast_planner_tests
  SOURCES test/grid_test.cc test/path_search_test.cc test/speed_profile_test.cc test/controller_test.cc
          test/conflict_test.cc test/agent_test.cc test/interaction_test.cc test/moving_grid_test.cc
          test/arrival_sync_test.cc test/lane_change_test.cc
  LIBS autocast_planner
  LABELS unit)
