# The fuzz harnesses (docs/RELIABILITY.md, "Fuzzing"): one body per loader and per request
# handler of the web app (targets.cpp), replayed over fuzz/corpus and fuzz/regressions by the
# suite (tests/fuzz), and with JUSTASK_FUZZ one libFuzzer binary that runs the harness named by
# $JUSTASK_FUZZ_TARGET (scripts/fuzz.sh).
add_library(justask_fuzz_targets STATIC targets.cpp)
target_include_directories(justask_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(justask_fuzz_targets PRIVATE JUSTASK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(justask_fuzz_targets PUBLIC justask_serve justask_train justask_agent justask_features)

if(JUSTASK_FUZZ)
  add_executable(justask_fuzz fuzz_main.cpp)
  target_link_libraries(justask_fuzz PRIVATE justask_fuzz_targets)
  target_link_options(justask_fuzz PRIVATE -fsanitize=fuzzer)
endif()
