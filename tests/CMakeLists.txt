find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per module (tests/<module>/*.cpp, globbed), linked to that module alone, so
# that a change in one module's tests relinks only its binary, and the modules below agent/
# are tested without libtorch (-DJUSTASK_TORCH=OFF). The layering test runs with core's.
# Tests that run the `justask` program get its path as JUSTASK_BINARY ("" when it is not
# built; they skip then).
if(TARGET justask)
  set(JUSTASK_PROGRAM "$<TARGET_FILE:justask>")
else()
  set(JUSTASK_PROGRAM "")
endif()

# Under AddressSanitizer every binary keeps Mesa's DRI driver loaded, so that leak reports name
# it (sanitizer_keep_dri.cpp).
set(sanitizer_sources "")
if(JUSTASK_SANITIZE MATCHES "(^|,)address(,|$)")
  set(sanitizer_sources ${CMAKE_CURRENT_SOURCE_DIR}/sanitizer_keep_dri.cpp)
endif()

function(justask_module_tests module library)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  list(APPEND sources ${sanitizer_sources})
  set(target justask_${module}_tests)
  add_executable(${target} ${sources} ${ARGN})
  target_link_libraries(${target} PRIVATE ${library} GTest::gtest_main)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE
    JUSTASK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    JUSTASK_BINARY="${JUSTASK_PROGRAM}")
  if(TARGET justask)
    add_dependencies(${target} justask)
  endif()
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${module})
endfunction()

justask_module_tests(core justask_core ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.cpp)
justask_module_tests(scene justask_scene)
justask_module_tests(navgraph justask_navgraph)
justask_module_tests(tasks justask_tasks)
justask_module_tests(renderer justask_renderer)
justask_module_tests(features justask_features)
if(JUSTASK_TORCH)
  justask_module_tests(agent justask_agent)
  justask_module_tests(train justask_train)
  justask_module_tests(serve justask_serve)
  justask_module_tests(app justask_train)
  justask_module_tests(fuzz justask_fuzz_targets)
  # Crash consistency (docs/RELIABILITY.md): every resumable job killed with SIGKILL at 3 random
  # moments (the seed is printed) and resumed to the uninterrupted run's output, and the main
  # writers under a file-size limit. `make kill-test` runs the documented 20 kills per job.
  add_test(NAME kill_schedule
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/kill_schedule.py
                   --justask $<TARGET_FILE:justask> --kills 3 --full-disk --quick
                   --jobs dataset,render-dataset,features,features-h5,cnn-train,agent-train,speaker-train,experiment-asa,serve)
  set_tests_properties(kill_schedule PROPERTIES TIMEOUT 900)
  # The sharded jobs under `mpirun -np 2` (docs/SCALING.md): the same bytes as one process, a
  # killed rank resumed (with 2 ranks and with 1), disagreeing ranks stopped, a failing rank named.
  find_program(MPIRUN mpirun)
  if(MPIRUN AND MPI_C_FOUND)
    add_test(NAME mpi_jobs
             COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/mpi_check.py --justask $<TARGET_FILE:justask>)
    set_tests_properties(mpi_jobs PROPERTIES TIMEOUT 600 LABELS mpi)
  endif()
endif()

# The Python modules' tests (python/tests, pytest with JUSTASK_PYTHON's interpreter): the batch
# MatterSim API, the v0.1 API (its own PYTHONPATH) and the justask package.
# Under AddressSanitizer (JUSTASK_SANITIZE=address...) the uninstrumented interpreter loads the
# instrumented modules: the ASan runtime must come first (LD_PRELOAD), and PYTHONMALLOC=malloc
# puts Python's objects in the heap that leak detection scans (pymalloc's arenas are mmap'ed:
# what only they point to would be reported as leaked). Only the interpreter gets LD_PRELOAD
# (ctest's environment of these tests), not the other tests' children (chromium, the shell).
set(python_sanitizer_env "")
if(JUSTASK_SANITIZE MATCHES "(^|,)address(,|$)")
  # libstdc++ is preloaded too: the interpreter does not link it, and ASan intercepts
  # __cxa_throw only in a libstdc++ loaded before it starts (else its CHECK fails at the first
  # C++ exception a module throws).
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
    OUTPUT_VARIABLE asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
    OUTPUT_VARIABLE cxx_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(python_sanitizer_env "LD_PRELOAD=${asan_runtime}:${cxx_runtime}" "PYTHONMALLOC=malloc")
endif()
if(TARGET mattersim_batch)
  foreach(suite mattersim mattersim_v01 justask)
    set(path ${JUSTASK_PYTHON_DIR})
    if(suite STREQUAL "mattersim_v01")
      set(path "${JUSTASK_PYTHON_DIR}/v01:${JUSTASK_PYTHON_DIR}")
    endif()
    add_test(NAME python.${suite}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${PROJECT_SOURCE_DIR}/python/tests/test_${suite}.py)
    set(env "PYTHONPATH=${path}" "JUSTASK_BINARY=${JUSTASK_PROGRAM}" "JUSTASK_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      ${python_sanitizer_env})
    set_tests_properties(python.${suite} PROPERTIES TIMEOUT 600 LABELS python ENVIRONMENT "${env}")
  endforeach()
endif()
