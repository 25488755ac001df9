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
  b.forward = Eigen::Vector3d(std::sin(h) * std::cos(e), std::cos(h) * std::cos(e), std::sin(e));
  b.right = Eigen::Vector3d(std::cos(h), -std::sin(h), 0.0);
  b.up = Eigen::Vector3d(-std::sin(h) * std::sin(e), -std::cos(h) * std::sin(e), std::cos(e));
  return b;
}

Eigen::Vector3d pixelRay(const CameraBasis& b, const RenderSettings& s, double px, double py) {
  const double tanV = std::tan(s.vfov / 2.0);
  const double tanH = tanV * double(s.width) / double(s.height);
  const double nx = (2.0 * px / double(s.width) - 1.0) * tanH;
  const double ny = (1.0 - 2.0 * py / double(s.height)) * tanV;
  return b.forward + nx * b.right + ny * b.up;
}

Eigen::Matrix4f viewMatrix(const CameraPose& p) {
  const CameraBasis b = cameraBasis(p.heading, p.elevation);
  const Eigen::Vector3d& c = p.position;
  // Rows: right, up, -forward; translation -R c, accumulated in double in axis order.
  const Eigen::Vector3d rows[3] = {b.right, b.up, -b.forward};
  Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
  for (int r = 0; r < 3; ++r) {
    double t = 0;
    for (int k = 0; k < 3; ++k) {
      m(r, k) = float(rows[r][k]);
      t -= rows[r][k] * c[k];
    }
    m(r, 3) = float(t);
  }
  m(3, 3) = 1.0f;
  return m;
}

Eigen::Matrix4f projectionMatrix(const RenderSettings& s) {
  const double f = 1.0 / std::tan(s.vfov / 2.0);
  const double aspect = double(s.width) / double(s.height);
  const double n = s.nearPlane, fa = s.farPlane;
  Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
  m(0, 0) = float(f / aspect);
  m(1, 1) = float(f);
  m(2, 2) = float((fa + n) / (n - fa));
  m(3, 2) = -1.0f;
  m(2, 3) = float(2.0 * fa * n / (n - fa));
  return m;
}

}  // namespace justask::renderer
