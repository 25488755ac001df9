file(GLOB JUSTASK_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(justask ${JUSTASK_APP_SOURCES})
target_link_libraries(justask PRIVATE justask_bench justask_serve justask_features justask_renderer justask_train justask_tasks justask_navgraph justask_core CLI11::CLI11)
