# train: imitation + A2C training, checkpoints, evaluation, experiments and reports; the
# default CNN's trainer. Sources are globbed so new files need no edit here.
file(GLOB JUSTASK_TRAIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(justask_train STATIC ${JUSTASK_TRAIN_SOURCES})
target_include_directories(justask_train PUBLIC include PRIVATE src)
target_link_libraries(justask_train PUBLIC justask_agent justask_features justask_tasks justask_navgraph justask_core
  PRIVATE Threads::Threads)
