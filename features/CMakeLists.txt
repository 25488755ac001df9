find_package(OpenCV REQUIRED COMPONENTS core imgproc dnn)
find_package(HDF5 REQUIRED COMPONENTS C)

add_library(justask_features STATIC
  src/feature_store.cpp
  src/extractor.cpp
  src/onnx_check.cpp
  src/precompute.cpp
  src/view_images.cpp
  src/dataset_scans.cpp
  src/render_dataset.cpp
)
target_include_directories(justask_features PUBLIC include PRIVATE src)
# Where defaultCnnPath() looks last for assets/models/default_cnn.onnx.
target_compile_definitions(justask_features PRIVATE JUSTASK_FEATURES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(justask_features SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(justask_features
  PUBLIC justask_renderer justask_tasks justask_navgraph justask_core
  PRIVATE opencv_core opencv_imgproc opencv_dnn onnx ${HDF5_C_LIBRARIES} Threads::Threads)
