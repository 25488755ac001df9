add_executable(justask main.cpp commands.cpp demo.cpp)
target_link_libraries(justask PRIVATE justask_bench justask_train justask_navgraph justask_core CLI11::CLI11)
