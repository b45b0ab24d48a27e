cmake_minimum_required(VERSION 3.25)
project(autocast VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AUTOCAST_WERROR "Treat warnings as errors (on in CI)" OFF)
option(AUTOCAST_SCHEDULER_RADIO_ONLY "Build only core, radio_models, scheduler and tools/studies (no SUMO/Embree/OpenCV)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(AUTOCAST_WERROR)
  add_compile_options(-Werror)
endif()

# Sanitizers for every target of this project (tools/sanitize, preset `asan`): a comma list for
# -fsanitize=, e.g. address,undefined. Any UBSan finding aborts (no recovery). The Debian libraries
# (libsumo, Embree, OpenCV, TBB, GoogleTest) are not instrumented; ASan still sees their heap.
# Keep AUTOCAST_WERROR off with it: GCC 12 gives false -Wmaybe-uninitialized in <regex> under ASan.
set(AUTOCAST_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined (empty: none)")
if(AUTOCAST_SANITIZE)
  set(AUTOCAST_SANITIZE_FLAGS -fsanitize=${AUTOCAST_SANITIZE} -fno-omit-frame-pointer)
  if(AUTOCAST_SANITIZE MATCHES "undefined")
    list(APPEND AUTOCAST_SANITIZE_FLAGS -fno-sanitize-recover=undefined)
  endif()
  add_compile_options(${AUTOCAST_SANITIZE_FLAGS})
  add_link_options(${AUTOCAST_SANITIZE_FLAGS})
endif()

include(CTest)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)

# Adds a GoogleTest executable from <module>/test/*.cc with the given ctest labels.
function(autocast_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" ENVIRONMENT "SUMO_HOME=/usr/share/sumo")
endfunction()

add_subdirectory(sim/core)
add_subdirectory(radio_models)
add_subdirectory(scheduler)
add_subdirectory(tools/studies)  # CLI studies on radio + scheduler only: built in radio-only mode too
if(NOT AUTOCAST_SCHEDULER_RADIO_ONLY)
  find_package(embree 3 REQUIRED)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
  find_package(SQLite3 REQUIRED)
  find_package(tomlplusplus REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json REQUIRED)
  find_library(SUMOCPP_LIBRARY sumocpp REQUIRED)
  add_subdirectory(scenarios)
  add_subdirectory(perception)
  add_subdirectory(planner)
  add_subdirectory(results)
  add_subdirectory(sim)
  add_subdirectory(tools)
endif()
