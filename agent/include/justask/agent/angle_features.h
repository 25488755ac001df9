#pragma once
// The EnvDrop angle feature: [sin h, cos h, sin e, cos e] repeated to 128 values
// (docs/CONVENTIONS.md, "EnvDrop base agent").

#include <array>

namespace justask::agent {

/// Size of the angle feature.
inline constexpr int kAngleFeatureSize = 128;

/// Writes the angle feature of relative heading `heading` and elevation `elevation`
/// (radians) to `out[0..127]`.
void angleFeature(double heading, double elevation, float* out);

/// The angle features of the 36 views relative to base heading index `headingIndex`
/// (0..11, views 0..35 in viewIndex order), 36 x 128 values, computed once per index.
const std::array<float, 36 * kAngleFeatureSize>& viewAngleFeatures(int headingIndex);

}  // namespace justask::agent
