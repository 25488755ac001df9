# agent: the navigation models (libtorch): EnvDrop base agent, oracle, asking policies, and the
# default CNN with its ONNX exporter. Sources are globbed so new files need no edit here.
file(GLOB JUSTASK_AGENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(justask_agent STATIC ${JUSTASK_AGENT_SOURCES})
target_include_directories(justask_agent PUBLIC include PRIVATE src)
target_link_libraries(justask_agent PUBLIC justask_features justask_tasks justask_navgraph justask_core ${TORCH_LIBRARIES}
  PRIVATE onnx Threads::Threads)
