# Results: metrics and outcome classification, the SQLite store, reports and regression compare.
add_library(autocast_results
  awareness.cc
  channel_log.cc
  channel_need.cc
  cp_metrics.cc
  env_awareness.cc
  fingerprint.cc
  geojson.cc
  outcome.cc
  params.cc
  metrics.cc
  ssm.cc
  store.cc
  report.cc
  stats.cc
  regress.cc
  v2x_stats.cc)
# GeographicLib (Debian libgeographiclib-dev) only for the GeoJSON export (geojson.cc).
find_library(GEOGRAPHICLIB_LIBRARY GeographicLib REQUIRED)
find_path(GEOGRAPHICLIB_INCLUDE GeographicLib/UTMUPS.hpp REQUIRED)
target_link_libraries(autocast_results
  PUBLIC autocast_core
  PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json ${GEOGRAPHICLIB_LIBRARY})
target_include_directories(autocast_results PRIVATE ${GEOGRAPHICLIB_INCLUDE})
# The report draws its PNGs with this matplotlib script (overridable at run time, see report.h).
target_compile_definitions(autocast_results PRIVATE
  AUTOCAST_REPORT_SCRIPT="${PROJECT_SOURCE_DIR}/results/plots/report.py")

autocast_test(autocast_results_tests
  SOURCES test/awareness_test.cc test/channel_need_test.cc test/env_awareness_test.cc test/fingerprint_test.cc test/geojson_test.cc test/outcome_test.cc test/metrics_test.cc test/store_test.cc test/store_inputs_test.cc test/report_test.cc test/regress_test.cc test/ssm_test.cc test/stats_test.cc test/v2x_stats_test.cc test/cpm_figures_test.cc
  LIBS autocast_results autocast_scenarios SQLite::SQLite3 nlohmann_json::nlohmann_json
  LABELS unit)
target_compile_definitions(autocast_results_tests PRIVATE AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
