# The `justask bench ...` targets, linked into the command line.
add_library(justask_bench STATIC sim_bench.cpp render_bench.cpp)
target_include_directories(justask_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(justask_bench PUBLIC justask_renderer justask_navgraph justask_core)
