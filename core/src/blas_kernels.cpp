#include "justask/core/blas_kernels.h"

#include <cstdlib>
#include <dlfcn.h>
#include <unistd.h>

namespace justask {

std::string blasCoreName() {
  using CoreName = char* (*)();
  auto fn = reinterpret_cast<CoreName>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  if (fn == nullptr) return {};
  const char* name = fn();
  return name != nullptr ? std::string(name) : std::string();
}

bool cpuHasAvx512() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
#else
  return false;
#endif
}

std::string preferredBlasCore() {
  const char* mode = std::getenv("JUSTASK_BLAS");
  if (mode != nullptr && std::string(mode) == "keep") return {};
  if (!cpuHasAvx512()) return {};
  const std::string core = blasCoreName();
  if (core.empty()) return {};  // not OpenBLAS
  // OpenBLAS's kernel sets that use AVX-512 (x86-64, 0.3.21).
  if (core == "SkylakeX" || core == "Cooperlake" || core == "SapphireRapids") return {};
  return "SkylakeX";
}

void selectBlasKernels(char** argv) {
  const std::string core = preferredBlasCore();
  if (core.empty()) return;
  const char* previous = std::getenv("OPENBLAS_CORETYPE");
  const std::string saved = previous != nullptr ? previous : "";
  if (setenv("OPENBLAS_CORETYPE", core.c_str(), 1) != 0 || setenv("JUSTASK_BLAS", "keep", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // execv failed: carry on with OpenBLAS's choice, the environment as it was.
  if (previous != nullptr) {
    setenv("OPENBLAS_CORETYPE", saved.c_str(), 1);
  } else {
    unsetenv("OPENBLAS_CORETYPE");
  }
  unsetenv("JUSTASK_BLAS");
}

}  // namespace justask
