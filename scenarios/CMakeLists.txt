# Placeholder until this module lands: an empty target so tools/ links.
add_library(autocast_scenarios INTERFACE)
target_link_libraries(autocast_scenarios INTERFACE autocast_core)
