add_library(autocast_core
  digest.cc
  event_queue.cc
  geometry.cc
  rng.cc
  trajectory.cc
  world.cc)
target_include_directories(autocast_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(autocast_core PUBLIC Eigen3::Eigen)

autocast_test(autocast_core_tests
  SOURCES test/event_queue_test.cc test/rng_test.cc test/geometry_test.cc test/status_test.cc test/digest_test.cc
  LIBS autocast_core
  LABELS unit)

# autocast::build_source() (build_info.h): the commit and dirtiness of the source tree, looked up on
# every build by build_info.cmake, which rewrites the generated .cc only when the answer changes.
set(AUTOCAST_BUILD_SOURCE_CC ${CMAKE_CURRENT_BINARY_DIR}/build_source.cc)
add_custom_target(autocast_build_source ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${AUTOCAST_BUILD_SOURCE_CC}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake
  BYPRODUCTS ${AUTOCAST_BUILD_SOURCE_CC}
  VERBATIM)
add_library(autocast_build_info STATIC ${AUTOCAST_BUILD_SOURCE_CC} build_info.h)
add_dependencies(autocast_build_info autocast_build_source)
target_include_directories(autocast_build_info PUBLIC ${PROJECT_SOURCE_DIR})

autocast_test(autocast_build_info_tests SOURCES test/build_info_test.cc LIBS autocast_build_info LABELS unit)
