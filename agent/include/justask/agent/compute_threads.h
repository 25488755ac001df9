#pragma once
// The process's compute threads for libtorch work: torch's intra-op pool and OpenBLAS's own
// pool, which torch::set_num_threads does not reach (core/blas_kernels.h).

namespace justask::agent {

/// n > 0: torch and OpenBLAS both run n threads. n <= 0 leaves their own defaults.
void setComputeThreads(int n);

}  // namespace justask::agent
