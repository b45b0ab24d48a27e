# Placeholder until this module lands: an empty target so tools/ links.
add_library(autocast_results INTERFACE)
target_link_libraries(autocast_results INTERFACE autocast_core)
