# Placeholder: this module gets its code in a later issue (see docs/ARCHITECTURE.md).
add_library(justask_features INTERFACE)
target_link_libraries(justask_features INTERFACE justask_renderer)
