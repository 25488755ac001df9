find_package(assimp REQUIRED)
find_package(embree 3 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(justask_scene STATIC
  src/scene.cpp
  src/mpcat40.cpp
  src/semantic_json.cpp
  src/mesh_loader.cpp
  src/ply_labels.cpp
  src/house_file.cpp
  src/robot.cpp
  src/ray_caster.cpp
  src/textures.cpp
  src/procedural_house.cpp
  src/mesh_builder.cpp
  src/furniture.cpp
  src/scene_export.cpp
)
target_include_directories(justask_scene PUBLIC include)
target_include_directories(justask_scene PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(justask_scene
  PUBLIC justask_core
  PRIVATE assimp::assimp embree ${urdfdom_LIBRARIES} opencv_core opencv_imgproc opencv_imgcodecs)
