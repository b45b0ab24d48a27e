# Placeholder until this module lands: an empty target so tools/ links.
add_library(autocast_perception INTERFACE)
target_link_libraries(autocast_perception INTERFACE autocast_core)
