find_package(GTest REQUIRED)
include(GoogleTest)

# Tests of the libtorch layers (agent/, train/) are globbed so that new files need no edit here.
file(GLOB JUSTASK_MODEL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/agent/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/train/*.cpp)

add_executable(justask_tests
  core/file_util_test.cpp
  core/blas_kernels_test.cpp
  layering_test.cpp
  navgraph/nav_graph_test.cpp
  navgraph/simulator_test.cpp
  navgraph/candidates_test.cpp
  navgraph/r2r_test.cpp
  navgraph/tokenizer_test.cpp
  navgraph/graph_builder_test.cpp
  navgraph/task_generator_test.cpp
  navgraph/exploration_test.cpp
  navgraph/bleu_test.cpp
  scene/loader_test.cpp
  scene/procedural_test.cpp
  scene/furniture_export_test.cpp
  scene/ray_caster_test.cpp
  renderer/camera_image_test.cpp
  renderer/gl_test.cpp
  renderer/embree_test.cpp
  renderer/agreement_test.cpp
  renderer/panorama_snapshot_test.cpp
  features/feature_store_test.cpp
  features/extractor_test.cpp
  features/precompute_test.cpp
  app/cli_test.cpp
  ${JUSTASK_MODEL_TESTS}
)
target_link_libraries(justask_tests PRIVATE justask_train justask_agent justask_features justask_renderer justask_navgraph justask_scene justask_core GTest::gtest_main)
target_include_directories(justask_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(justask_tests PRIVATE
  JUSTASK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  JUSTASK_BINARY="$<TARGET_FILE:justask>")
add_dependencies(justask_tests justask)
gtest_discover_tests(justask_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
