# Placeholder until this module lands: an empty target so tools/ links.
add_library(autocast_radio INTERFACE)
target_link_libraries(autocast_radio INTERFACE autocast_core)
