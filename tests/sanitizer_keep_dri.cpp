// Linked into the test binaries of an AddressSanitizer build only (tests/CMakeLists.txt).
// Mesa's EGL loads its DRI driver (swrast_dri.so) at eglInitialize and unloads it at
// eglTerminate; what the driver allocated and never freed is reported by LeakSanitizer at exit
// with "<unknown module>" frames, which no suppression can name. Kept loaded for the whole
// process (RTLD_NODELETE), the driver's frames carry its name and scripts/sanitizers/lsan.supp
// suppresses them (Mesa's leaks, not ours). Without the driver installed this does nothing.
#include <dlfcn.h>

#include <initializer_list>

namespace {

[[maybe_unused]] const bool kDriverKept = [] {
  for (const char* path : {"/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so", "/usr/lib/dri/swrast_dri.so"}) {
    if (dlopen(path, RTLD_NOW | RTLD_NODELETE) != nullptr) return true;
  }
  return false;
}();

}  // namespace
