# Placeholder: this module gets its code in a later issue (see docs/ARCHITECTURE.md).
add_library(justask_scene INTERFACE)
target_link_libraries(justask_scene INTERFACE justask_core)
