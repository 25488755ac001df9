# Placeholder: this module gets its code in a later issue (see docs/ARCHITECTURE.md).
add_library(justask_train INTERFACE)
target_link_libraries(justask_train INTERFACE justask_agent)
