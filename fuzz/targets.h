#pragma once
// The fuzz harnesses (docs/RELIABILITY.md, "Fuzzing"): one per loader of files made elsewhere
// and per request handler of the web app. Each feeds any bytes to the real loader, as the
// file or text a user would give it, and enforces the error rule: the loader returns, or
// throws a justask::Error whose message names the input. Anything else (another exception,
// an error that does not name the input, a crash, a leak, a hang) is a finding; the harness
// throws HarnessFailure for what it detects itself.
//
// libFuzzer runs one harness per process (fuzz_main.cpp, $JUSTASK_FUZZ_TARGET); the suite
// replays fuzz/corpus/<name>/ and fuzz/regressions/<name>/ through every harness
// (tests/fuzz).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace justask::fuzz {

/// What a harness found wrong beyond a crash: an error of the wrong type or one that does
/// not name the input, or a result that breaks the loader's own promise.
class HarnessFailure : public std::logic_error {
 public:
  explicit HarnessFailure(const std::string& message) : std::logic_error(message) {}
};

/// Runs `load`: a justask::Error must name `source` (the input's file path or source name),
/// else HarnessFailure; any other exception escapes (libFuzzer aborts on it). True when the
/// input loaded, false when it was refused with a good error.
bool expectNamedError(const std::string& source, const std::function<void()>& load);

struct Target {
  const char* name;  ///< also the corpus folder's name
  const char* what;  ///< the loader it drives
  /// True when the input loaded (or the request was accepted), false when it was refused.
  bool (*run)(const uint8_t* data, size_t size);
};

/// Every harness, in a fixed order.
const std::vector<Target>& targets();
/// The harness called `name`, or nullptr.
const Target* findTarget(const std::string& name);

}  // namespace justask::fuzz
