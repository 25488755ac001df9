# tasks: what an agent is asked to do and how it is scored, on top of the navigation graphs:
# the tokenizer and vocabulary, R2R task files, trajectories, metrics, BLEU, task generation,
# the procedural datasets, baselines and the exploration (interaction) logs.
add_library(justask_tasks STATIC
  src/r2r_tasks.cpp
  src/tokenizer.cpp
  src/trajectory.cpp
  src/metrics.cpp
  src/baselines.cpp
  src/task_generator.cpp
  src/dataset.cpp
  src/exploration.cpp
  src/bleu.cpp
  src/path_sampling.cpp
  src/task_files.cpp
)
target_include_directories(justask_tasks PUBLIC include)
target_link_libraries(justask_tasks PUBLIC justask_navgraph justask_scene justask_core)
