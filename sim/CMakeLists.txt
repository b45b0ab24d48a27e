# Placeholder until this module lands: an empty target so tools/ links.
add_library(autocast_sim INTERFACE)
target_link_libraries(autocast_sim INTERFACE autocast_core)
