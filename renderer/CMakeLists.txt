# Placeholder: this module gets its code in a later issue (see docs/ARCHITECTURE.md).
add_library(justask_renderer INTERFACE)
target_link_libraries(justask_renderer INTERFACE justask_navgraph)
