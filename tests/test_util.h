#pragma once
// Helpers shared by the tests: the real data in ../shared/data and small inline graphs.

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>

#include <gtest/gtest.h>

namespace justask::testing {

/// `<project>/../shared/data`, or $JUSTASK_SHARED_DATA where that is set (an empty or missing
/// folder: no shared data, as in a user's clone).
inline std::string sharedData() {
  if (const char* d = std::getenv("JUSTASK_SHARED_DATA")) return d;
  return std::string(JUSTASK_SOURCE_DIR) + "/../shared/data";
}
inline std::string connectivityDir() { return sharedData() + "/matterport/connectivity"; }
inline std::string r2rDir() { return sharedData() + "/r2r"; }
inline bool haveSharedData() {
  return std::filesystem::exists(connectivityDir() + "/scans.txt") &&
         std::filesystem::exists(r2rDir() + "/R2R_val_seen.json");
}

/// A fresh empty folder under the test temp dir.
inline std::string freshDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "justask_" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// The message of the exception of type E that `f` throws, or "no error".
template <typename E>
std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "no error";
}

/// Restores an environment variable, as it was when the guard was made, when it goes out of scope.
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

}  // namespace justask::testing

/// Skips the test, visibly, when ../shared/data is absent.
#define JUSTASK_REQUIRE_SHARED_DATA()                                                   \
  do {                                                                                  \
    if (!::justask::testing::haveSharedData())                                          \
      GTEST_SKIP() << "shared data not found at " << ::justask::testing::sharedData()   \
                   << " (real-data test skipped)";                                      \
  } while (0)

/// Skips the test, visibly, when this build has no `justask` program (configured with
/// -DJUSTASK_TORCH=OFF: the libraries below agent/ alone).
#define JUSTASK_REQUIRE_PROGRAM()                                                          \
  do {                                                                                     \
    if (std::string(JUSTASK_BINARY).empty())                                               \
      GTEST_SKIP() << "the justask program is not built (configured with -DJUSTASK_TORCH=OFF)"; \
  } while (0)
