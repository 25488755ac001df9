# Placeholder: this module gets its code in a later issue (see docs/ARCHITECTURE.md).
add_library(justask_agent INTERFACE)
target_link_libraries(justask_agent INTERFACE justask_features)
