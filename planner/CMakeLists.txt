# Placeholder until this module lands: an empty target so tools/ links.
add_library(autocast_planner INTERFACE)
target_link_libraries(autocast_planner INTERFACE autocast_core)
