#include "justask/agent/compute_threads.h"

#include <ATen/Parallel.h>

#include "justask/core/blas_kernels.h"

namespace justask::agent {

void setComputeThreads(int n) {
  if (n <= 0) return;
  at::set_num_threads(n);
  setBlasThreads(n);
}

}  // namespace justask::agent
