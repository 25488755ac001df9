#pragma once
// Views rendered from Matterport skybox images the way the original Matterport3D simulator
// (MatterSim) renders them: the six faces as one OpenGL cube map (face k of the skybox on GL
// face skyboxGlFace(k), rows top to bottom as t = 0..1, GL_LINEAR, clamp to edge, no mipmaps,
// no seamless filtering), shown so that texture direction d appears at world direction
// -R_pose d (panorama.h works this through). A pinhole view (heading clockwise from +y,
// elevation up positive, vertical FOV, square pixels; docs/CONVENTIONS.md) is sampled on the
// CPU: bilinear RGB and depth per face, as the GPU would.
//
// Units: depth images of the dataset (`<pano>_skybox_depth_small.png`) hold euclidean
// distance in 0.25 mm (uint16); MatterSim's shader turns it into z-depth (distance along the
// camera's forward axis) in the same 0.25 mm units, and so does renderSkyboxView.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace justask::renderer {

/// One viewpoint's skybox as cube-map textures.
struct SkyboxTextures {
  int size = 0;       ///< RGB face side, pixels
  int depthSize = 0;  ///< depth face side, pixels (0: no depth)
  /// The six GL faces (0 +X, 1 -X, 2 +Y, 3 -Y, 4 +Z, 5 -Z) one after the other, face f at
  /// f * size * size: size * size texels each, row t, column s, each R | G << 8 | B << 16 (one
  /// 32-bit load per texel, two channels per multiply; one buffer, so one gather base), and
  /// one spare texel at the end (loadSkyboxTextures adds it): with it the vector sampler reads
  /// texels in pairs; without it renderSkyboxView samples with the scalar loop.
  std::vector<uint32_t> rgb;
  const uint32_t* rgbFace(int f) const { return rgb.data() + size_t(f) * size_t(size) * size_t(size); }
  /// By GL face: depthSize * depthSize euclidean distances, 0.25 mm units; empty without depth.
  std::array<std::vector<uint16_t>, 6> depth;
  /// Rotation of the viewpoint's connectivity pose (R_pose, poseRotation).
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  bool hasDepth() const { return depthSize > 0; }
};

/// The file a skybox loads from in `dir` (MatterSim's `<scan>/matterport_skybox_images/`):
/// `<pano>_skybox_small.jpg` (six faces side by side, face k at x = k * height) when it exists,
/// else the six `<pano>_skybox<k>_sami.jpg`. Depth: `<pano>_skybox_depth_small.png`.
/// Throws IoError naming the missing or unreadable file (InvalidArgument for bad sizes).
SkyboxTextures loadSkyboxTextures(const std::string& dir, const std::string& pano,
                                  const Eigen::Matrix3d& rotation, bool depth);

/// Whether `dir` holds the RGB skybox of `pano` (either form).
bool hasSkybox(const std::string& dir, const std::string& pano);

/// Renders a width x height view (vfov radians) looking at `heading`, `elevation` (radians)
/// from the skybox's centre. `bgr` receives width * height * 3 bytes, rows top to bottom,
/// in OpenCV's B, G, R order (MatterSim's state.rgb); `depth` (may be null; needs
/// sky.hasDepth()) receives width * height z-depths in 0.25 mm units. Rows are split over
/// `threads` threads (0 = the cores this process may use, at most 8; small images use one).
/// Throws InvalidArgument for a bad size or FOV, or depth requested without depth textures.
void renderSkyboxView(const SkyboxTextures& sky, double heading, double elevation, int width, int height,
                      double vfov, uint8_t* bgr, uint16_t* depth, int threads = 0);

}  // namespace justask::renderer
