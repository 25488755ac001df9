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
  src/house_strips.cpp
  src/floor_planner.cpp
  src/floor_planner_openings.cpp
  src/house_builder.cpp
  src/house_fixtures.cpp
  src/house_furnish.cpp
  src/mesh_builder.cpp
  src/furniture.cpp
  src/furniture_object.cpp
  src/furniture_planner.cpp
  src/furniture_items.cpp
  src/furniture_fixtures.cpp
  src/furniture_decor.cpp
  src/furniture_lights.cpp
  src/furniture_bedrooms.cpp
  src/furniture_wet_rooms.cpp
  src/furniture_kitchen.cpp
  src/furniture_living.cpp
  src/scene_export.cpp
)
target_include_directories(justask_scene PUBLIC include)
target_include_directories(justask_scene PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(justask_scene
  PUBLIC justask_core Eigen3::Eigen
  PRIVATE assimp::assimp embree ${urdfdom_LIBRARIES} opencv_core opencv_imgproc opencv_imgcodecs)
