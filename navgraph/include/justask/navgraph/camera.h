#pragma once
// Camera settings that decide what the simulator lets an agent navigate to, and the
// discretized 36-view panorama of R2R (docs/CONVENTIONS.md).

#include <cmath>

namespace justask::navgraph {

constexpr double kPi = 3.14159265358979323846;
constexpr int kHeadingCount = 12;                              ///< discretized headings
constexpr int kElevationCount = 3;                             ///< -30, 0, +30 degrees
constexpr int kViewCount = kHeadingCount * kElevationCount;    ///< 36 views
constexpr double kHeadingIncrement = 2.0 * kPi / kHeadingCount;  ///< 30 degrees, radians
constexpr double kElevationIncrement = kPi / 6.0;               ///< 30 degrees, radians

/// Pixel size and vertical field of view of the agent's camera.
struct CameraConfig {
  int width = 640;                ///< pixels
  int height = 480;               ///< pixels
  double vfov = kPi / 3.0;        ///< vertical field of view, radians (60 degrees)
  /// Throws InvalidArgument on a non-positive size or a FOV outside (0, pi).
  void validate() const;
  /// Cosine of MatterSim's horizontal half-FOV, approximated as vfov * width / height / 2.
  double cosHalfHfov() const { return std::cos(vfov * width / height / 2.0); }
};

/// Heading of a discretized view, radians in [0, 2pi).
inline double viewHeading(int viewIndex) { return (viewIndex % kHeadingCount) * kHeadingIncrement; }
/// Elevation of a discretized view, radians (-30, 0 or +30 degrees).
inline double viewElevation(int viewIndex) {
  return (viewIndex / kHeadingCount - 1) * kElevationIncrement;
}

/// Wraps an angle into [-pi, pi).
double wrapToPi(double angle);
/// Wraps a heading into [0, 2pi) the way MatterSim does (fmod, then add 2pi while negative).
double wrapHeading(double heading);

}  // namespace justask::navgraph
