# Fuzz harnesses, one per input parser (tools/fuzz/run). With AUTOCAST_FUZZ=ON (clang) each becomes a
# libFuzzer binary fuzz_<name>; in the normal build each becomes fuzz_<name>_replay, a ctest that runs
# the harness once over its committed corpus and regression inputs.
set(AUTOCAST_FUZZ_HARNESSES scenario_toml sweep_toml set_param results_db)
# The cooperation modes' names reach the parameter schema from sim's registry (sim/modes.cc). The
# scenario parsers take them from the scenarios tests' stand-ins (the same three names) instead of
# linking autocast_sim: clang 14 cannot build sim (it lacks C++20 lambda captures of structured
# bindings), and the fuzz build stays small.
set(AUTOCAST_FUZZ_LIBS_scenario_toml autocast_scenarios)
set(AUTOCAST_FUZZ_LIBS_sweep_toml autocast_scenarios)
set(AUTOCAST_FUZZ_LIBS_set_param autocast_scenarios)
set(AUTOCAST_FUZZ_LIBS_results_db autocast_results)
set(AUTOCAST_FUZZ_MODES ${PROJECT_SOURCE_DIR}/scenarios/test/mode_stand_ins.cc)
set(AUTOCAST_FUZZ_EXTRA_scenario_toml ${AUTOCAST_FUZZ_MODES})
set(AUTOCAST_FUZZ_EXTRA_sweep_toml ${AUTOCAST_FUZZ_MODES})
set(AUTOCAST_FUZZ_EXTRA_set_param ${AUTOCAST_FUZZ_MODES})

foreach(h ${AUTOCAST_FUZZ_HARNESSES})
  if(AUTOCAST_FUZZ)
    set(target fuzz_${h})
    add_executable(${target} ${h}.cc ${AUTOCAST_FUZZ_EXTRA_${h}})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    set(target fuzz_${h}_replay)
    add_executable(${target} ${h}.cc replay_main.cc ${AUTOCAST_FUZZ_EXTRA_${h}})
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h})
    endif()
    add_test(NAME ${target} COMMAND ${target} ${inputs})
    set_tests_properties(${target} PROPERTIES LABELS unit)
  endif()
  target_link_libraries(${target} PRIVATE ${AUTOCAST_FUZZ_LIBS_${h}})
endforeach()
