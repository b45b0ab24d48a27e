add_subdirectory(render)

# The `autocast` CLI: one cmd_*.cc per subcommand group, registered in main.cc.
add_executable(autocast
  main.cc
  cli_util.cc
  cmd_scenarios.cc
  cmd_lidar.cc
  cmd_channel.cc
  cmd_bench_scheduler.cc
  cmd_results.cc
  cmd_sweep.cc
  cmd_slurm.cc
  sweep_plan.cc
  supervise.cc
  cmd_render.cc
  cmd_export.cc
  cmd_validate.cc)
target_link_libraries(autocast PRIVATE
  autocast_render autocast_studies
  autocast_sim autocast_scenarios autocast_radio autocast_perception autocast_planner
  autocast_scheduler autocast_results autocast_core autocast_build_info
  CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(autocast PRIVATE AUTOCAST_VERSION="${PROJECT_VERSION}"
  AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Benchmarks: every tools/bench/*.cc becomes build/tools/bench/<name> (Google Benchmark or a plain main).
file(GLOB AUTOCAST_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cc)
foreach(src ${AUTOCAST_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  set_target_properties(bench_${name} PROPERTIES OUTPUT_NAME ${name} RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/bench)
  target_link_libraries(bench_${name} PRIVATE
    autocast_studies autocast_sim autocast_scenarios autocast_radio autocast_perception autocast_planner
    autocast_scheduler autocast_results autocast_core benchmark::benchmark nlohmann_json::nlohmann_json)
  target_compile_definitions(bench_${name} PRIVATE AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

autocast_test(autocast_cli_tests SOURCES tests/cli_test.cc LIBS autocast_core LABELS sumo)
target_compile_definitions(autocast_cli_tests PRIVATE AUTOCAST_BIN="$<TARGET_FILE:autocast>"
  AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(autocast_cli_tests autocast)

# Run identity from the inputs' content, crashes inside SUMO, failed runs in sweeps (issue 35).
autocast_test(autocast_run_identity_tests SOURCES tests/run_identity_test.cc LIBS autocast_core LABELS sumo)
target_compile_definitions(autocast_run_identity_tests PRIVATE AUTOCAST_BIN="$<TARGET_FILE:autocast>"
  AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(autocast_run_identity_tests autocast)

# The SUMO-input fuzzer's findings, replayed (tools/fuzz/sumo_inputs.py; tools/fuzz/run fuzzes).
add_test(NAME autocast_sumo_inputs_replay
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/sumo_inputs.py replay $<TARGET_FILE:autocast>
          ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/sumo_inputs/connection_replaced_segfaults_libsumo.json
          ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/sumo_inputs/unknown_route_edge_two_line_message.json)
set_tests_properties(autocast_sumo_inputs_replay PROPERTIES LABELS sumo ENVIRONMENT "SUMO_HOME=/usr/share/sumo")

# Issue 36: the results commands never write over their inputs or a database, readers write nothing,
# merge resolves conflicts by rule, sweep files that say two things are refused. No SUMO run.
autocast_test(autocast_results_safety_tests SOURCES tests/results_safety_test.cc LIBS autocast_results autocast_core)
target_compile_definitions(autocast_results_safety_tests PRIVATE AUTOCAST_BIN="$<TARGET_FILE:autocast>"
  AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(autocast_results_safety_tests autocast)

autocast_test(autocast_repeat_cli_tests SOURCES tests/repeat_cli_test.cc
  LIBS autocast_results nlohmann_json::nlohmann_json LABELS sumo)
target_compile_definitions(autocast_repeat_cli_tests PRIVATE AUTOCAST_BIN="$<TARGET_FILE:autocast>"
  AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(autocast_repeat_cli_tests autocast)

autocast_test(autocast_validate_tests SOURCES tests/validate_test.cc LIBS autocast_core LABELS slow)
target_compile_definitions(autocast_validate_tests PRIVATE AUTOCAST_BIN="$<TARGET_FILE:autocast>")
# validate runs the LiDAR bench beside the CLI.
add_dependencies(autocast_validate_tests autocast bench_lidar)

autocast_test(autocast_render_tests SOURCES tests/render_test.cc
  LIBS autocast_render autocast_results nlohmann_json::nlohmann_json LABELS sumo)
target_compile_definitions(autocast_render_tests PRIVATE AUTOCAST_BIN="$<TARGET_FILE:autocast>")
add_dependencies(autocast_render_tests autocast)

autocast_test(autocast_sweep_tests SOURCES tests/sweep_test.cc LIBS autocast_results LABELS slow)
target_compile_definitions(autocast_sweep_tests PRIVATE AUTOCAST_BIN="$<TARGET_FILE:autocast>"
  AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(autocast_sweep_tests autocast)

# Crash/near-miss regression against the committed baseline: the 12-configuration CI subset x seeds
# 1-5 (60 runs), compared by exact tests over the repetitions. Regenerate the baseline with:
#   rm -f results/baseline/ci.sqlite && autocast sweep scenarios/sweeps/ci.toml --repeat 5 --jobs 2 --db results/baseline/ci.sqlite
add_test(NAME autocast_ci_regression
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/ci_regression.sh $<TARGET_FILE:autocast> ${PROJECT_SOURCE_DIR})
set_tests_properties(autocast_ci_regression PROPERTIES LABELS slow ENVIRONMENT "SUMO_HOME=/usr/share/sumo")

# The channel-knee study in CI size (issue 34): its sweep runs and report --json has channel_need rows.
add_test(NAME autocast_channel_knee_quick
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/channel_knee_quick.sh $<TARGET_FILE:autocast> ${PROJECT_SOURCE_DIR})
set_tests_properties(autocast_channel_knee_quick PROPERTIES LABELS slow ENVIRONMENT "SUMO_HOME=/usr/share/sumo")

# Crash-safe storage: SIGKILL at 20 seeded moments and resume, two concurrent writers, a read-only
# path and a full disk (tools/tests/crash_safety.sh).
add_test(NAME autocast_crash_safety
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/crash_safety.sh $<TARGET_FILE:autocast> ${PROJECT_SOURCE_DIR})
set_tests_properties(autocast_crash_safety PROPERTIES LABELS slow ENVIRONMENT "SUMO_HOME=/usr/share/sumo")

# Sweeps on Slurm: a single-node cluster started by the test (tools/slurm/local_cluster), a 4-task
# array against a local sweep, a cancelled task resubmitted, and bad input (tools/tests/slurm_sweep.sh).
# Skipped (exit 77) without root or Slurm, except under CI=true, where that fails.
add_test(NAME autocast_slurm_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/slurm_sweep.sh $<TARGET_FILE:autocast> ${PROJECT_SOURCE_DIR})
set_tests_properties(autocast_slurm_sweep PROPERTIES LABELS slow SKIP_RETURN_CODE 77 TIMEOUT 900
  ENVIRONMENT "SUMO_HOME=/usr/share/sumo")
