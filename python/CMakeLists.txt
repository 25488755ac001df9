# The Python layer (docs/PYTHON.md), beside app/: pybind11 modules over the libraries.
#   build/python/MatterSim*.so       the Matterport3D simulator's batch API (import MatterSim)
#   build/python/v01/MatterSim*.so   its v0.1 single-agent API (PYTHONPATH=build/python/v01)
#   build/python/justask/            the justask package (_core*.so + the Python files)
# Built for the interpreter JUSTASK_PYTHON_EXECUTABLE (default /usr/bin/python3, where Debian's
# numpy and pytest live).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the modules are built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

# NO_EXTRAS: no link-time optimisation (a faster link, and nothing for -Werror to trip on).
# The static libraries a module links must be position independent.
set_target_properties(justask_core justask_scene justask_navgraph justask_tasks justask_renderer justask_features
  PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(JUSTASK_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "Where the Python modules are built")

add_library(justask_mattersim STATIC src/mattersim_core.cpp)
set_target_properties(justask_mattersim PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(justask_mattersim PUBLIC src)
target_link_libraries(justask_mattersim PUBLIC justask_renderer justask_navgraph justask_scene justask_core)

pybind11_add_module(mattersim_batch NO_EXTRAS src/mattersim_batch.cpp)
target_link_libraries(mattersim_batch PRIVATE justask_mattersim)
set_target_properties(mattersim_batch PROPERTIES OUTPUT_NAME MatterSim
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

pybind11_add_module(mattersim_v01 NO_EXTRAS src/mattersim_v01.cpp)
target_link_libraries(mattersim_v01 PRIVATE justask_mattersim)
set_target_properties(mattersim_v01 PROPERTIES OUTPUT_NAME MatterSim
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/v01)

pybind11_add_module(justask_python NO_EXTRAS src/justask_module.cpp)
target_link_libraries(justask_python PRIVATE justask_features justask_tasks justask_renderer justask_navgraph
  justask_scene justask_core)
set_target_properties(justask_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/justask)
file(GLOB package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/justask/*.py)
foreach(f ${package_files})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${CMAKE_CURRENT_BINARY_DIR}/justask/${name} COPYONLY)
endforeach()
