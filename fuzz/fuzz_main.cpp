// The libFuzzer entry points: the harness named by $JUSTASK_FUZZ_TARGET (fuzz/targets.h) runs
// on every input; an exception it lets through is a finding (reported, then abort, so that
// libFuzzer keeps the input).

#include <cstdio>
#include <cstdlib>
#include <exception>

#include "targets.h"

namespace {
const justask::fuzz::Target* target = nullptr;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* name = std::getenv("JUSTASK_FUZZ_TARGET");
  target = name ? justask::fuzz::findTarget(name) : nullptr;
  if (!target) {
    std::fprintf(stderr, "set JUSTASK_FUZZ_TARGET to one of:");
    for (const auto& t : justask::fuzz::targets()) std::fprintf(stderr, " %s", t.name);
    std::fprintf(stderr, "\n");
    std::exit(2);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)target->run(data, size);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "justask fuzz %s: %s\n", target->name, e.what());
    std::abort();
  }
  return 0;
}
