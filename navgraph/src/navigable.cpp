#include "justask/navgraph/navigable.h"

#include <cmath>

#include "justask/core/error.h"
#include "justask/navgraph/camera.h"

namespace justask::navgraph {

void CameraConfig::validate() const {
  if (width <= 0 || height <= 0) {
    throw InvalidArgument("camera size must be positive, got " + std::to_string(width) + "x" +
                          std::to_string(height));
  }
  if (!(vfov > 0.0 && vfov < kPi)) {
    throw InvalidArgument("camera vfov must be in (0, pi) radians, got " + std::to_string(vfov));
  }
}

double wrapToPi(double angle) {
  double a = std::fmod(angle + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  return a - kPi;
}

double wrapHeading(double heading) {
  double h = std::fmod(heading, 2.0 * kPi);
  while (h < 0.0) h += 2.0 * kPi;
  return h;
}

void computeNavigable(const NavGraph& graph, int vp, double heading, double elevation,
                      double cosHalfHfov, std::vector<NavigableLocation>& out) {
  out.clear();
  out.push_back({&graph.viewpoint(vp), 0.0, 0.0, 0.0});
  // MatterSim's camera direction: single-precision (cos(pi/2 - h), sin(pi/2 - h)).
  const double adjusted = kPi / 2.0 - heading;
  const float cx = float(std::cos(adjusted));
  const float cy = float(std::sin(adjusted));
  for (const NavEdge& e : graph.navigable(vp)) {
    const float cosAngle = e.ux * cx + e.uy * cy;
    if (!(double(cosAngle) >= cosHalfHfov)) continue;
    const float cross = e.dx * cy - e.dy * cx;
    const float dot = e.dx * cx + e.dy * cy;
    NavigableLocation loc;
    loc.viewpoint = &graph.viewpoint(e.target);
    loc.relHeading = double(std::atan2(cross, dot));  // float atan2, as MatterSim
    loc.relElevation = e.elevation - elevation;
    loc.relDistance = e.distance;
    out.push_back(loc);
  }
  // Stable insertion sort on the angular distance from the view centre (lists are short).
  auto key = [](const NavigableLocation& l) {
    return std::sqrt(l.relHeading * l.relHeading + l.relElevation * l.relElevation);
  };
  for (size_t i = 2; i < out.size(); ++i) {
    NavigableLocation cur = out[i];
    const double k = key(cur);
    size_t j = i;
    while (j > 1 && key(out[j - 1]) > k) {
      out[j] = out[j - 1];
      --j;
    }
    out[j] = cur;
  }
}

}  // namespace justask::navgraph
