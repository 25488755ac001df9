#pragma once
// Wall-clock stopwatch.

#include <chrono>

namespace justask {

/// Measures elapsed wall-clock time from construction or the last reset().
class Stopwatch {
 public:
  Stopwatch() : start_(Clock::now()) {}
  void reset() { start_ = Clock::now(); }
  /// Seconds since start.
  double seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
};

}  // namespace justask
