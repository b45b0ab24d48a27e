# autocast_radio: 3GPP V2V channel, SINR/PER, PHY timing and the three MACs. Depends on autocast_core only
# (no SUMO / Embree / OpenCV / SQLite): it builds and tests with AUTOCAST_SCHEDULER_RADIO_ONLY=ON.
add_library(autocast_radio
  pathloss.cc
  pathloss_reference.cc
  link_state.cc
  shadowing.cc
  link_budget.cc
  per.cc
  phy.cc
  mac_kind.cc
  data_plane_mac.cc
  medium.cc
  tdma_mac.cc
  csma_mac.cc
  sps_mac.cc
  sps_bulk.cc
  metrics.cc)
target_link_libraries(autocast_radio PUBLIC autocast_core)

autocast_test(autocast_radio_tests
  SOURCES test/pathloss_test.cc test/shadowing_test.cc test/per_phy_test.cc test/mac_test.cc test/sps_bulk_test.cc test/data_plane_mac_test.cc
  LIBS autocast_radio
  LABELS unit)
