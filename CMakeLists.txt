cmake_minimum_required(VERSION 3.20)
project(justask VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(JUSTASK_WERROR "Treat compiler warnings as errors" OFF)
add_compile_options(-Wall -Wextra)
if(JUSTASK_WERROR)
  add_compile_options(-Werror)
endif()

find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# libtorch and ONNX define imported targets used by agent/, train/, bench/ and the tests.
find_package(Torch REQUIRED)
find_package(ONNX REQUIRED)

# Layers, bottom to top (docs/ARCHITECTURE.md): each links only to the ones below it.
add_subdirectory(core)
add_subdirectory(scene)
add_subdirectory(navgraph)
add_subdirectory(renderer)
add_subdirectory(features)
add_subdirectory(agent)
add_subdirectory(train)
add_subdirectory(bench)
add_subdirectory(app)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
