# autocast_studies: parameter studies behind the CLI, not used by a simulation run: the highway channel
# study (autocast channel), the intersection instance generator and the scheduler study
# (autocast bench-scheduler). Core, radio and scheduler only (no SUMO / Embree / OpenCV / SQLite), so it
# builds and tests with AUTOCAST_SCHEDULER_RADIO_ONLY=ON too.
add_library(autocast_studies
  highway_study.cc
  generator.cc
  sweep.cc
  ieee80211p_reference.cc
  umh_mode4_reference.cc)
target_link_libraries(autocast_studies PUBLIC autocast_radio autocast_scheduler autocast_core)

autocast_test(autocast_studies_tests
  SOURCES test/highway_study_test.cc test/generator_test.cc test/sweep_test.cc test/umh_mode4_reference_test.cc
  LIBS autocast_studies
  LABELS unit)
target_compile_definitions(autocast_studies_tests PRIVATE AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# 802.11p against the published simulation of Sepulcre et al. 2021 (~2 min in Release on a loaded 2-core machine): label slow.
autocast_test(autocast_ieee80211p_reference_tests
  SOURCES test/ieee80211p_reference_test.cc
  LIBS autocast_studies
  LABELS slow)
target_compile_definitions(autocast_ieee80211p_reference_tests PRIVATE AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
