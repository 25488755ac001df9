#pragma once
// Random draws of the procedural houses (floor plan, architecture, textures, furniture). Each
// house draws from one std::mt19937_64, whose sequence the standard fixes; the conversions
// below are our own, not the library's distributions, so that a seed gives the same house with
// every standard library.
//
// Two families of real-valued draws, which differ in their arithmetic and are both kept (the
// houses already made depend on every bit of them):
//  - 24-bit float draws (unit24, uniform24, chance24): textures and furniture;
//  - 53-bit double draws (unit53, uniform53, chance53): the floor plan and the architecture.
// The integer draws (uniformInt, pickOne, shuffleVector, seed32) serve both.

#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace justask::scene {

/// Uniform in [0, 1): the top 24 bits of one draw, as a float.
inline float unit24(std::mt19937_64& r) { return float(r() >> 40) * (1.0f / 16777216.0f); }
/// Uniform in [a, b): a + (b - a) * unit24.
inline float uniform24(std::mt19937_64& r, float a, float b) { return a + (b - a) * unit24(r); }
/// True with probability p: unit24 < p.
inline bool chance24(std::mt19937_64& r, float p) { return unit24(r) < p; }

/// Uniform in [0, 1): the top 53 bits of one draw, as a double.
inline double unit53(std::mt19937_64& r) { return double(r() >> 11) * (1.0 / 9007199254740992.0); }
/// Uniform in [a, b): a + float(unit53) * (b - a).
inline float uniform53(std::mt19937_64& r, float a, float b) { return a + float(unit53(r)) * (b - a); }
/// True with probability p: unit53 < p.
inline bool chance53(std::mt19937_64& r, double p) { return unit53(r) < p; }

/// Uniform in [lo, hi] (inclusive; one draw modulo the count).
inline int uniformInt(std::mt19937_64& r, int lo, int hi) { return lo + int(r() % uint64_t(hi - lo + 1)); }
/// A uniformly chosen element of non-empty `v`.
template <typename T>
const T& pickOne(std::mt19937_64& r, const std::vector<T>& v) {
  return v[size_t(uniformInt(r, 0, int(v.size()) - 1))];
}
/// Fisher-Yates shuffle of v[keep..] (the first `keep` elements stay in place).
template <typename T>
void shuffleVector(std::mt19937_64& r, std::vector<T>& v, size_t keep = 0) {
  for (size_t i = v.size(); i > keep + 1; --i) std::swap(v[i - 1], v[keep + size_t(r() % uint64_t(i - keep))]);
}
/// A 32-bit seed: the top half of one draw.
inline uint32_t seed32(std::mt19937_64& r) { return uint32_t(r() >> 32); }

}  // namespace justask::scene
