add_executable(justask main.cpp commands.cpp demo.cpp scene_command.cpp navgraph_build_command.cpp
  dataset_commands.cpp render_commands.cpp doctor_command.cpp render_bench_command.cpp
  features_commands.cpp)
target_link_libraries(justask PRIVATE justask_bench justask_features justask_renderer justask_train justask_navgraph justask_core CLI11::CLI11)
