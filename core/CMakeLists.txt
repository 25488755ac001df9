add_library(justask_core STATIC
  src/error.cpp
  src/file_util.cpp
  src/isolate.cpp
  src/ranks.cpp
  src/append_log.cpp
  src/bench_table.cpp
  src/progress.cpp
  src/json_util.cpp
  src/string_util.cpp
  src/blas_kernels.cpp
)
target_include_directories(justask_core PUBLIC include)
target_link_libraries(justask_core PUBLIC nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})

# MPI for the sharded jobs (core/ranks.h; found at the top level): optional.
if(MPI_C_FOUND)
  target_link_libraries(justask_core PUBLIC MPI::MPI_C)
  target_compile_definitions(justask_core PRIVATE JUSTASK_HAVE_MPI)
endif()
