#pragma once
// Cheap deterministic random numbers for benchmarks, so that what is measured is the code
// under test, not the random number generator.

#include <cstdint>

namespace justask::bench {

struct XorShift {
  uint64_t s;  ///< state; must not be 0
  uint64_t next() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return s;
  }
  /// Uniform in [0, 1).
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
};

}  // namespace justask::bench
