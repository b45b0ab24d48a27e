add_library(autocast_core
  event_queue.cc
  geometry.cc
  rng.cc
  trajectory.cc
  world.cc)
target_include_directories(autocast_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(autocast_core PUBLIC Eigen3::Eigen)

autocast_test(autocast_core_tests
  SOURCES test/event_queue_test.cc test/rng_test.cc test/geometry_test.cc test/status_test.cc
  LIBS autocast_core
  LABELS unit)
