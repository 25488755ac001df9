add_library(justask_navgraph STATIC
  src/nav_graph.cpp
  src/navigable.cpp
  src/simulator.cpp
  src/candidates.cpp
  src/teacher.cpp
  src/sim_script.cpp
  src/graph_stats.cpp
  src/graph_builder.cpp
)
target_include_directories(justask_navgraph PUBLIC include)
target_link_libraries(justask_navgraph PUBLIC justask_scene justask_core)
