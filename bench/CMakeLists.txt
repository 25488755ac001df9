# The `justask bench ...` targets, linked into the command line.
file(GLOB JUSTASK_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(justask_bench STATIC ${JUSTASK_BENCH_SOURCES})
target_include_directories(justask_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(justask_bench PUBLIC justask_serve justask_train justask_agent justask_features justask_renderer justask_tasks justask_navgraph justask_core)
