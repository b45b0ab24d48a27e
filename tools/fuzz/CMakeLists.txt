# Fuzz harnesses, one per input parser (tools/fuzz/run). With AUTOCAST_FUZZ=ON (clang) each becomes a
# libFuzzer binary fuzz_<name>; in the normal build each becomes fuzz_<name>_replay, a ctest that runs
# the harness once over its committed corpus and regression inputs.
set(AUTOCAST_FUZZ_HARNESSES scenario_toml sweep_toml set_param results_db)
# The scenario parsers link autocast_sim for its cooperation modes: sim/modes.cc hands their names to
# the parameter schema (sim/modes.h), so `mode = autocast` parses as it does in the CLI.
set(AUTOCAST_FUZZ_LIBS_scenario_toml autocast_sim)
set(AUTOCAST_FUZZ_LIBS_sweep_toml autocast_sim)
set(AUTOCAST_FUZZ_LIBS_set_param autocast_sim)
set(AUTOCAST_FUZZ_LIBS_results_db autocast_results)

foreach(h ${AUTOCAST_FUZZ_HARNESSES})
  if(AUTOCAST_FUZZ)
    set(target fuzz_${h})
    add_executable(${target} ${h}.cc)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    set(target fuzz_${h}_replay)
    add_executable(${target} ${h}.cc replay_main.cc)
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h})
    endif()
    add_test(NAME ${target} COMMAND ${target} ${inputs})
    set_tests_properties(${target} PROPERTIES LABELS unit)
  endif()
  target_link_libraries(${target} PRIVATE ${AUTOCAST_FUZZ_LIBS_${h}})
endforeach()
