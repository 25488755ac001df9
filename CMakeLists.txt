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

# libFuzzer harnesses (fuzz/, `make fuzz`, docs/RELIABILITY.md): clang, every target built with
# coverage, AddressSanitizer and UndefinedBehaviorSanitizer; only the harness binary is linked
# with libFuzzer's main.
option(JUSTASK_FUZZ "Build the libFuzzer harnesses (clang-14; instruments every target)" OFF)
if(JUSTASK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "JUSTASK_FUZZ needs clang (CXX=clang++-14 CC=clang-14), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Sanitizers (docs/RELIABILITY.md, "Sanitizers"): -DJUSTASK_SANITIZE=address,undefined or
# =thread instruments every target of the project (libraries, tests, the program, the Python
# modules), at -O1 -g; undefined behaviour stops the process. Unset, nothing changes.
set(JUSTASK_SANITIZE "" CACHE STRING "Sanitizers to build with (-fsanitize=<list>), e.g. address,undefined or thread")
if(JUSTASK_SANITIZE)
  set(sanitize_flags -fsanitize=${JUSTASK_SANITIZE} -fno-omit-frame-pointer)
  if(JUSTASK_SANITIZE MATCHES "(^|,)undefined(,|$)")
    list(APPEND sanitize_flags -fno-sanitize-recover=undefined)
  endif()
  add_compile_options(${sanitize_flags} -O1 -g)
  add_link_options(${sanitize_flags})
  message(STATUS "justask: sanitizers ${JUSTASK_SANITIZE}")
endif()

find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# Points, directions, poses and rotations (scene, navgraph, renderer public headers).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# ONNX (libonnx): the features' check of a model before OpenCV DNN reads it, and agent's exporter.
find_package(ONNX REQUIRED)
# MPI (Open MPI) for the jobs shared by several processes (core/ranks.h, docs/SCALING.md):
# optional, justask runs as one process without it.
find_package(MPI COMPONENTS C QUIET)
# libtorch defines imported targets used by agent/, train/, bench/ and the tests.
# Without them (-DJUSTASK_TORCH=OFF) only the modules below agent/ and their tests are built:
# core, scene, navgraph, tasks, renderer and features need neither.
option(JUSTASK_TORCH "Build the libtorch modules (agent, train), the benchmarks and the justask program" ON)
if(JUSTASK_TORCH)
  find_package(Torch REQUIRED)
endif()

# Layers, bottom to top (docs/ARCHITECTURE.md): each links only to the ones below it.
add_subdirectory(core)
add_subdirectory(scene)
add_subdirectory(navgraph)
add_subdirectory(tasks)
add_subdirectory(renderer)
add_subdirectory(features)
if(JUSTASK_TORCH)
  add_subdirectory(agent)
  add_subdirectory(train)
  add_subdirectory(serve)
  add_subdirectory(bench)
  add_subdirectory(app)
endif()
# The fuzz harnesses' bodies (always built: the suite replays their corpora) and, with
# JUSTASK_FUZZ, the libFuzzer binary. Beside app/: may use every library module.
if(JUSTASK_TORCH)
  add_subdirectory(fuzz)
endif()
# The Python modules (MatterSim, justask): pybind11, beside app/ (docs/PYTHON.md).
option(JUSTASK_PYTHON "Build the Python modules (pybind11)" ON)
if(JUSTASK_PYTHON)
  add_subdirectory(python)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
