add_library(autocast_scenarios params.cc rsu_sites.cc run_config.cc scenario.cc sumo_files.cc sweep.cc)
# radio_models and scheduler (core-only libraries) for their enums in RunConfig.
# results (core-only in its public headers) for rsu=geo:LAT,LON: the WGS84 -> map conversion (GeographicLib stays in results).
target_link_libraries(autocast_scenarios PUBLIC autocast_core autocast_radio autocast_scheduler PRIVATE autocast_results tomlplusplus::tomlplusplus)
target_compile_definitions(autocast_scenarios PRIVATE AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

autocast_test(autocast_scenarios_tests
  SOURCES test/mode_stand_ins.cc test/params_test.cc test/run_config_test.cc test/scenario_test.cc test/sumo_files_test.cc test/sweep_test.cc
  LIBS autocast_scenarios
  LABELS unit)
target_compile_definitions(autocast_scenarios_tests PRIVATE AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
