// OpenBLAS kernel selection (core/blas_kernels.h), tested here because it needs OpenBLAS in the
// process, as in the justask program (libtorch links it). The re-execution itself is checked
// through the command line (tests/app/cli_test.cpp, Cli.DoctorRunsAvx512BlasKernelsWhereTheCpuHasThem).

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "justask/core/blas_kernels.h"
#include "justask/core/error.h"
#include "test_util.h"

namespace {

using justask::testing::EnvGuard;

TEST(BlasKernels, NamesTheRunningOpenBlasKernels) {
  // libtorch runs on OpenBLAS here (README: libopenblas0-pthread).
  EXPECT_FALSE(justask::blasCoreName().empty());
  EXPECT_EQ(justask::blasDescription(), "OpenBLAS " + justask::blasCoreName());
  EXPECT_TRUE(justask::blasCoreUsesAvx512("SkylakeX"));
  EXPECT_FALSE(justask::blasCoreUsesAvx512("Haswell"));
}

TEST(BlasKernels, SetsOpenBlasThreads) {
  const int before = justask::blasThreads();
  ASSERT_GE(before, 1);
  justask::setBlasThreads(1);
  EXPECT_EQ(justask::blasThreads(), 1);
  justask::setBlasThreads(2);
  EXPECT_EQ(justask::blasThreads(), 2);
  justask::setBlasThreads(0);  // not a thread count: ignored
  EXPECT_EQ(justask::blasThreads(), 2);
  justask::setBlasThreads(before);
}

TEST(BlasKernels, PrefersAvx512KernelsOnlyWhereTheCpuHasThemAndTheyAreNotRunning) {
  EnvGuard guard("JUSTASK_BLAS");
  unsetenv("JUSTASK_BLAS");
  const std::string core = justask::blasCoreName();
  const std::string want = justask::cpuHasAvx512() && !justask::blasCoreUsesAvx512(core) ? "SkylakeX" : "";
  EXPECT_EQ(justask::preferredBlasCore(), want) << "running " << core;
  setenv("JUSTASK_BLAS", "auto", 1);
  EXPECT_EQ(justask::preferredBlasCore(), want);
  setenv("JUSTASK_BLAS", "keep", 1);
  EXPECT_EQ(justask::preferredBlasCore(), "");
  setenv("JUSTASK_BLAS", "fast", 1);
  EXPECT_THROW(justask::preferredBlasCore(), justask::InvalidArgument);
}

}  // namespace
