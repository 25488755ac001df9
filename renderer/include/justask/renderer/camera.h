#pragma once
// Cameras of the renderer, in the conventions of docs/CONVENTIONS.md: world z-up, metres;
// heading from +y, clockwise seen from above; elevation up positive; forward
// (sin h cos e, cos h cos e, sin e). Images: row 0 at the top, pinhole projection with the
// given vertical FOV and square pixels (horizontal FOV from the aspect ratio).

#include <array>
#include <string>

#include "justask/scene/scene.h"

namespace justask::renderer {

/// Where the camera is and where it looks.
struct CameraPose {
  double x = 0, y = 0, z = 0;  ///< camera centre, metres
  double heading = 0;          ///< radians, clockwise from +y
  double elevation = 0;        ///< radians, up positive
};

/// How light reaches the image.
enum class Shading {
  Lit,    ///< albedo * (kAmbient + (1 - kAmbient) * |n . v|): a headlight, for procedural scenes
  Unlit,  ///< albedo only, for photographic meshes such as Matterport's
};
constexpr float kAmbient = 0.35f;  ///< ambient share of the Lit model

/// What to render and at which size. Validated by validate().
struct RenderSettings {
  int width = 640;                  ///< pixels
  int height = 480;                 ///< pixels
  double vfov = 1.0471975511965976; ///< vertical field of view, radians, in (0, pi)
  bool rgb = true;
  bool depth = false;               ///< float metres
  bool euclideanDepth = false;      ///< distance to the camera centre instead of z-depth
  bool semantic = false;            ///< mpcat40 category and instance ids
  int antialias = 1;                ///< samples per pixel side (1 = off, 2 = 4 samples...)
  Shading shading = Shading::Lit;
  float nearPlane = 0.05f;          ///< metres: nothing nearer is drawn
  float farPlane = 100.0f;          ///< metres
  /// Throws InvalidArgument naming the bad value.
  void validate() const;
};

/// Camera basis: forward, right and up unit vectors in the world frame.
struct CameraBasis {
  std::array<double, 3> forward, right, up;
};
CameraBasis cameraBasis(double heading, double elevation);

/// World-space direction (not normalised; forward component 1) through pixel position
/// (px, py), in pixels from the top-left image corner (pixel centres at +0.5).
std::array<double, 3> pixelRay(const CameraBasis& basis, const RenderSettings& s, double px, double py);

/// Column-major 4x4 OpenGL view and projection matrices for the pose and settings.
std::array<float, 16> viewMatrix(const CameraPose& pose);
std::array<float, 16> projectionMatrix(const RenderSettings& s);

}  // namespace justask::renderer
