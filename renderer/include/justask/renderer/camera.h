#pragma once
// Cameras of the renderer, in the conventions of docs/CONVENTIONS.md: world z-up, metres;
// heading from +y, clockwise seen from above; elevation up positive; forward
// (sin h cos e, cos h cos e, sin e). Images: row 0 at the top, pinhole projection with the
// given vertical FOV and square pixels (horizontal FOV from the aspect ratio).

#include <string>

#include <Eigen/Core>

#include "justask/scene/scene.h"

namespace justask::renderer {

/// Where the camera is and where it looks.
struct CameraPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< camera centre, world frame, metres
  double heading = 0;                                  ///< radians, clockwise from +y
  double elevation = 0;                                ///< radians, up positive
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
  Eigen::Vector3d forward = Eigen::Vector3d::Zero(), right = Eigen::Vector3d::Zero(), up = Eigen::Vector3d::Zero();
};
CameraBasis cameraBasis(double heading, double elevation);

/// World-space direction (not normalised; forward component 1) through pixel position
/// (px, py), in pixels from the top-left image corner (pixel centres at +0.5).
Eigen::Vector3d pixelRay(const CameraBasis& basis, const RenderSettings& s, double px, double py);

/// OpenGL view and projection matrices for the pose and settings (Eigen's column-major
/// storage, so data() is what glUniformMatrix4fv takes with transpose = GL_FALSE).
Eigen::Matrix4f viewMatrix(const CameraPose& pose);
Eigen::Matrix4f projectionMatrix(const RenderSettings& s);

}  // namespace justask::renderer
