#include "justask/agent/angle_features.h"

#include <cmath>
#include <mutex>

namespace justask::agent {

void angleFeature(double heading, double elevation, float* out) {
  const float v[4] = {float(std::sin(heading)), float(std::cos(heading)), float(std::sin(elevation)),
                      float(std::cos(elevation))};
  for (int i = 0; i < kAngleFeatureSize; ++i) out[i] = v[i % 4];
}

const std::array<float, 36 * kAngleFeatureSize>& viewAngleFeatures(int headingIndex) {
  static std::array<std::array<float, 36 * kAngleFeatureSize>, 12> table;
  static std::once_flag once;
  std::call_once(once, [] {
    const double step = M_PI / 6.0;
    for (int base = 0; base < 12; ++base) {
      for (int view = 0; view < 36; ++view) {
        // EnvDrop: heading = (view % 12) * 30deg - base heading, elevation = (view / 12 - 1) * 30deg.
        angleFeature((view % 12 - base) * step, (view / 12 - 1) * step,
                     table[size_t(base)].data() + view * kAngleFeatureSize);
      }
    }
  });
  return table[size_t(((headingIndex % 12) + 12) % 12)];
}

}  // namespace justask::agent
