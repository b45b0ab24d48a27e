# Placeholder until this module lands: an empty target so tools/ links.
add_library(autocast_scheduler INTERFACE)
target_link_libraries(autocast_scheduler INTERFACE autocast_core)
