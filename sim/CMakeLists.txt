add_library(autocast_sim
  actor_plan.cc
  bare_traffic.cc
  attack.cc
  clusters.cc
  control_plane.cc
  cooperation.cc
  cooperation_setup.cc
  cooperation_sharing.cc
  cp_figures.cc
  cp_metrics.cc
  cpm.cc
  data_plane.cc
  distributed.cc
  faults.cc
  fleet.cc
  misbehaviour.cc
  oracle.cc
  parallel.cc
  path.cc
  planning.cc
  rsu.cc
  run.cc
  run_record.cc
  run_setup.cc
  sumocfg_ego.cc
  sensing.cc
  sumo_network.cc
  ssm_crosscheck.cc
  sumo_traffic.cc)
target_link_libraries(autocast_sim
  PUBLIC autocast_core autocast_build_info autocast_scenarios autocast_results autocast_perception autocast_planner autocast_radio autocast_scheduler
  PRIVATE ${SUMOCPP_LIBRARY} TBB::tbb)
target_compile_definitions(autocast_sim PRIVATE AUTOCAST_VERSION="${PROJECT_VERSION}")
# sim/modes.cc hands the cooperation modes' names to the parameter schema while its statics initialise
# (sim/modes.h): compiled into every binary that links autocast_sim, never dropped from the archive.
add_library(autocast_sim_modes OBJECT modes.cc)
target_link_libraries(autocast_sim_modes PRIVATE autocast_core autocast_scenarios autocast_results autocast_perception autocast_planner
                      autocast_radio autocast_scheduler)
target_sources(autocast_sim INTERFACE $<TARGET_OBJECTS:autocast_sim_modes>)

autocast_test(autocast_sim_path_tests SOURCES test/path_test.cc LIBS autocast_sim LABELS unit)
autocast_test(autocast_sim_tests SOURCES test/run_test.cc test/sumo_traffic_test.cc test/occlusion_test.cc test/cooperation_test.cc test/sensor_phase_test.cc test/fault_test.cc test/attack_test.cc LIBS autocast_sim LABELS sumo)
autocast_test(autocast_sim_visibility_tests SOURCES test/visibility_agreement_test.cc LIBS autocast_sim LABELS sumo)
autocast_test(autocast_sim_ssm_tests SOURCES test/ssm_crosscheck_test.cc LIBS autocast_sim LABELS sumo)
autocast_test(autocast_sim_stage_tests
  SOURCES test/clusters_test.cc test/cp_metrics_test.cc test/fleet_test.cc test/sensing_test.cc test/control_plane_test.cc test/rsu_test.cc test/data_plane_test.cc test/planning_test.cc test/attack_stage_test.cc
          test/fault_injection_test.cc test/misbehaviour_test.cc test/distributed_stage_test.cc test/oracle_test.cc test/cp_figures_test.cc test/modes_test.cc test/cpm_test.cc test/parallel_test.cc
  LIBS autocast_sim LABELS unit)
autocast_test(autocast_sim_cpm_tests SOURCES test/cpm_scenario_test.cc LIBS autocast_sim LABELS sumo)
autocast_test(autocast_sim_penetration_tests SOURCES test/penetration_test.cc test/distributed_test.cc LIBS autocast_sim LABELS sumo)
target_compile_definitions(autocast_sim_penetration_tests PRIVATE AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
autocast_test(autocast_sim_buildings_tests SOURCES test/buildings_test.cc LIBS autocast_sim LABELS sumo)
target_compile_definitions(autocast_sim_buildings_tests PRIVATE AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
autocast_test(autocast_sim_ego_tests SOURCES test/sumo_ego_test.cc test/long_route_ego_test.cc LIBS autocast_sim LABELS sumo)
target_compile_definitions(autocast_sim_ego_tests PRIVATE AUTOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
