// OpenBLAS kernel selection (core/blas_kernels.h). The re-execution itself is checked through
// the command line (tests/app/cli_test.cpp, Cli.DoctorRunsAvx512BlasKernelsWhereTheCpuHasThem).

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "justask/core/blas_kernels.h"

namespace {

// Restores an environment variable when the test ends.
struct EnvGuard {
  std::string name, value;
  bool had;
  explicit EnvGuard(const char* n) : name(n) {
    const char* v = std::getenv(n);
    had = v != nullptr;
    if (had) value = v;
  }
  ~EnvGuard() {
    if (had) {
      setenv(name.c_str(), value.c_str(), 1);
    } else {
      unsetenv(name.c_str());
    }
  }
};

TEST(BlasKernels, NamesTheRunningOpenBlasKernels) {
  // libtorch runs on OpenBLAS here (README: libopenblas0-pthread).
  EXPECT_FALSE(justask::blasCoreName().empty());
}

TEST(BlasKernels, PrefersAvx512KernelsOnlyWhereTheCpuHasThemAndTheyAreNotRunning) {
  EnvGuard guard("JUSTASK_BLAS");
  unsetenv("JUSTASK_BLAS");
  const std::string core = justask::blasCoreName();
  const bool running512 = core == "SkylakeX" || core == "Cooperlake" || core == "SapphireRapids";
  const std::string want = justask::cpuHasAvx512() && !running512 ? "SkylakeX" : "";
  EXPECT_EQ(justask::preferredBlasCore(), want) << "running " << core;
  setenv("JUSTASK_BLAS", "keep", 1);
  EXPECT_EQ(justask::preferredBlasCore(), "");
}

}  // namespace
