#include "justask/core/blas_kernels.h"

#include "justask/core/error.h"

#include <cstdlib>
#include <dlfcn.h>
#include <unistd.h>
#include <vector>

namespace justask {

std::string blasCoreName() {
  using CoreName = char* (*)();
  auto fn = reinterpret_cast<CoreName>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  if (fn == nullptr) return {};
  const char* name = fn();
  return name != nullptr ? std::string(name) : std::string();
}

int blasThreads() {
  using GetThreads = int (*)();
  auto fn = reinterpret_cast<GetThreads>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  return fn != nullptr ? fn() : 0;
}

void setBlasThreads(int n) {
  using SetThreads = void (*)(int);
  auto fn = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (fn != nullptr && n >= 1) fn(n);
}

std::string blasDescription() {
  const std::string core = blasCoreName();
  return core.empty() ? "not OpenBLAS" : "OpenBLAS " + core;
}

bool blasCoreUsesAvx512(const std::string& core) {
  return core == "SkylakeX" || core == "Cooperlake" || core == "SapphireRapids";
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
  if (mode != nullptr && std::string(mode) != "keep" && std::string(mode) != "auto") {
    throw InvalidArgument("environment variable JUSTASK_BLAS: expected 'keep' or 'auto', got '" + std::string(mode) + "'");
  }
  if (mode != nullptr && std::string(mode) == "keep") return {};
  if (!cpuHasAvx512()) return {};
  const std::string core = blasCoreName();
  if (core.empty() || blasCoreUsesAvx512(core)) return {};  // not OpenBLAS, or already AVX-512
  return "SkylakeX";
}

std::vector<std::pair<std::string, std::string>> preferredEnvironment(bool runsTorch) {
  std::vector<std::pair<std::string, std::string>> env;
  const std::string core = preferredBlasCore();
  if (!core.empty()) {
    env.emplace_back("OPENBLAS_CORETYPE", core);
    env.emplace_back("JUSTASK_BLAS", "keep");
  }
  if (runsTorch && std::getenv("OMP_WAIT_POLICY") == nullptr) env.emplace_back("OMP_WAIT_POLICY", "PASSIVE");
  return env;
}

void selectThreadingAndBlas(char** argv, bool runsTorch) {
  const auto env = preferredEnvironment(runsTorch);
  if (env.empty()) return;
  // The variables as they were, to restore when the re-execution fails.
  struct Saved {
    std::string name;
    bool had;
    std::string value;
  };
  std::vector<Saved> saved;
  bool set = true;
  for (const auto& [name, value] : env) {
    const char* v = std::getenv(name.c_str());
    saved.push_back({name, v != nullptr, v != nullptr ? v : ""});
    set = set && setenv(name.c_str(), value.c_str(), 1) == 0;
  }
  if (set) execv("/proc/self/exe", argv);
  // Not re-executed: carry on with the environment as it was.
  for (const auto& s : saved) {
    if (s.had) {
      setenv(s.name.c_str(), s.value.c_str(), 1);
    } else {
      unsetenv(s.name.c_str());
    }
  }
}

}  // namespace justask
