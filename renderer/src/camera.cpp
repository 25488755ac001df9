#include "justask/renderer/camera.h"

#include <cmath>

#include "justask/core/error.h"

namespace justask::renderer {

void RenderSettings::validate() const {
  if (width <= 0 || height <= 0) {
    throw InvalidArgument("render size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  }
  if (width > 16384 || height > 16384) {
    throw InvalidArgument("render size at most 16384, got " + std::to_string(width) + "x" + std::to_string(height));
  }
  if (!(vfov > 0.0 && vfov < 3.14159265358979323846)) {
    throw InvalidArgument("vertical FOV must be in (0, 180) degrees, got " +
                          std::to_string(vfov * 180.0 / 3.14159265358979323846) + " degrees");
  }
  if (antialias < 1 || antialias > 8) {
    throw InvalidArgument("antialias samples per side must be in [1, 8], got " + std::to_string(antialias));
  }
  if (!(nearPlane > 0 && farPlane > nearPlane)) {
    throw InvalidArgument("clip planes must satisfy 0 < near < far, got " + std::to_string(nearPlane) + ", " +
                          std::to_string(farPlane));
  }
  if (!rgb && !depth && !semantic) throw InvalidArgument("nothing to render: rgb, depth and semantic are all off");
}

CameraBasis cameraBasis(double h, double e) {
  CameraBasis b;
  b.forward = {std::sin(h) * std::cos(e), std::cos(h) * std::cos(e), std::sin(e)};
  b.right = {std::cos(h), -std::sin(h), 0.0};
  b.up = {-std::sin(h) * std::sin(e), -std::cos(h) * std::sin(e), std::cos(e)};
  return b;
}

std::array<double, 3> pixelRay(const CameraBasis& b, const RenderSettings& s, double px, double py) {
  const double tanV = std::tan(s.vfov / 2.0);
  const double tanH = tanV * double(s.width) / double(s.height);
  const double nx = (2.0 * px / double(s.width) - 1.0) * tanH;
  const double ny = (1.0 - 2.0 * py / double(s.height)) * tanV;
  return {b.forward[0] + nx * b.right[0] + ny * b.up[0], b.forward[1] + nx * b.right[1] + ny * b.up[1],
          b.forward[2] + nx * b.right[2] + ny * b.up[2]};
}

std::array<float, 16> viewMatrix(const CameraPose& p) {
  const CameraBasis b = cameraBasis(p.heading, p.elevation);
  const double c[3] = {p.x, p.y, p.z};
  // Rows: right, up, -forward; translation -R c. Column-major storage m[col * 4 + row].
  const std::array<double, 3> rows[3] = {b.right, b.up, {-b.forward[0], -b.forward[1], -b.forward[2]}};
  std::array<float, 16> m{};
  for (int r = 0; r < 3; ++r) {
    double t = 0;
    for (int k = 0; k < 3; ++k) {
      m[size_t(k * 4 + r)] = float(rows[r][size_t(k)]);
      t -= rows[r][size_t(k)] * c[k];
    }
    m[size_t(12 + r)] = float(t);
  }
  m[15] = 1.0f;
  return m;
}

std::array<float, 16> projectionMatrix(const RenderSettings& s) {
  const double f = 1.0 / std::tan(s.vfov / 2.0);
  const double aspect = double(s.width) / double(s.height);
  const double n = s.nearPlane, fa = s.farPlane;
  std::array<float, 16> m{};
  m[0] = float(f / aspect);
  m[5] = float(f);
  m[10] = float((fa + n) / (n - fa));
  m[11] = -1.0f;
  m[14] = float(2.0 * fa * n / (n - fa));
  return m;
}

}  // namespace justask::renderer
