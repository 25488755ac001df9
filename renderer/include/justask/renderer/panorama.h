#pragma once
// Panoramas around one camera centre: the 36 discretized views of R2R, cube maps,
// equirectangular images and Matterport-style skyboxes that the original Matterport3D
// simulator (MatterSim) can read. World frame z-up, metres; headings clockwise from +y.
//
// Cube map (CubeMap, renderCubeMap): six square 90-degree pinhole faces in the order
//   0 +x (heading 90 deg), 1 -x (heading 270), 2 +y (heading 0), 3 -y (heading 180),
//   4 +z (up: elevation +90, heading 0), 5 -z (down: elevation -90, heading 0),
// each rendered as the view of that CameraPose: faces 0..3 upright (image top = +z,
// image right = forward x up); face 4: image top = -y, image right = +x; face 5: image
// top = +y, image right = +x (what a camera facing +y sees after tilting down).
//
// Equirectangular image (W x H): pixel centre (c + 0.5, r + 0.5) looks at heading
// 2 pi (c + 0.5) / W (heading 0 = world +y at the left edge, increasing to the right, i.e.
// clockwise seen from above) and elevation pi/2 - pi (r + 0.5) / H (+90 deg at the top,
// -90 at the bottom). RGB is resampled bilinearly from a cube map, depth (EUCLIDEAN
// distance, metres) and semantic ids with the nearest texel.
//
// Matterport skybox (Skybox): six face images `<pano>_skybox<k>_sami.jpg`, k = 0..5, and
// `<pano>_skybox_small.jpg` (the six faces 512 x 512 side by side, face k at x = 512 k).
// MatterSim uploads face k as GL cube face 0 -> +Y, 1 -> +Z, 2 -> +X, 3 -> -Z, 4 -> -X,
// 5 -> -Y (rows top to bottom as t = 0..1) and draws the cube with Model = R_pose * Scale,
// View = Rx(elevation - pi/2) Rz(pi + heading), reading the framebuffer bottom row first.
// Worked through, the pixel it shows for texture direction d (cube-map space) is the world
// direction w = -R_pose d, for every heading and elevation. So texel (i, j) of face k must
// show the world along -R_pose * dirGL(k, sc = 2 (i + 0.5) / N - 1, tc = 2 (j + 0.5) / N - 1)
// with dirGL the inverse of the OpenGL cube-map face selection (skyboxFaceDirection). R_pose
// is the rotation of the viewpoint's connectivity pose. With Matterport's poses (camera y
// axis = world down), face 0 is the ceiling, 1..4 the horizon clockwise, 5 the floor; with
// kSkyboxCanonicalPose, face 1 looks along +y (heading 0), 2 along +x, 3 along -y, 4 along
// -x, all upright, 0 up and 5 down. With an identity rotation (what navgraph's graph
// builder writes today) MatterSim is equally consistent (w = -d), but the face centres
// then look along 0 -y, 1 -z (floor), 2 -x, 3 +z (ceiling), 4 +x, 5 +y: right for MatterSim,
// not the face meaning other skybox tools assume.
// Skybox depth (`<pano>_skybox_depth_small.png`): euclidean distance in Matterport's
// 0.25 mm units (uint16), as the simulator's depth_to_skybox.py writes it.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "justask/renderer/renderer.h"

namespace justask::renderer {

/// The 36 discretized views around `centre` (world, metres) in viewIndex order: view i has
/// heading (i % 12) * 30 deg and elevation (i / 12 - 1) * 30 deg (base heading 0 = world +y).
std::vector<CameraPose> discretizedViewPoses(const Eigen::Vector3d& centre);
/// Renders the 36 views (one renderMany call) with the given settings (default 640x480,
/// vfov 60 deg). Frames in viewIndex order.
std::vector<Frame> renderDiscretizedViews(Renderer& renderer, const Eigen::Vector3d& centre,
                                          const RenderSettings& settings);

/// Cube-map faces, in this order (see the file comment for their orientation).
enum class CubeFace { PosX = 0, NegX = 1, PosY = 2, NegY = 3, PosZ = 4, NegZ = 5 };

/// The camera of one cube face at `centre` (vfov 90 deg, square).
CameraPose cubeFacePose(CubeFace face, const Eigen::Vector3d& centre);

/// Six rendered faces. Each face frame is (size + 2 border) pixels square: the central
/// size x size pixels are exactly the 90-degree face, the border extends it (for seamless
/// bilinear resampling).
struct CubeMap {
  int size = 0;     ///< face side without border, pixels
  int border = 0;   ///< extra pixels on every side of every face
  bool euclidean = false;  ///< depth holds euclidean distance (else z-depth of each face)
  std::array<Frame, 6> faces;
  /// Face k without its border.
  Frame face(CubeFace f) const;
};

/// Renders a cube map at `centre`. `settings` gives what to render (rgb / depth /
/// semantic, shading, antialias, clip planes); its width, height and vfov are replaced.
/// Depth is euclidean when settings.euclideanDepth is set.
CubeMap renderCubeMap(Renderer& renderer, const Eigen::Vector3d& centre, int size, const RenderSettings& settings,
                      int border = 1);

/// The cube face a world direction falls on, and the direction's coordinates on it:
/// nx = (dir . right) / (dir . forward), ny = (dir . up) / (dir . forward), both in [-1, 1]
/// (face pixel x = (nx + 1) N / 2, y = (1 - ny) N / 2).
CubeFace cubeFaceOf(const Eigen::Vector3d& dir, double& nx, double& ny);

/// Bilinear RGB of the cube map in world direction `dir` (rgb 0..255, not rounded).
Eigen::Vector3f sampleCubeRgb(const CubeMap& cube, const Eigen::Vector3d& dir);
/// Nearest-texel index into cube.faces[face] data for `dir` (for depth and labels).
size_t nearestCubeTexel(const CubeMap& cube, const Eigen::Vector3d& dir, int& face);

/// Unit world direction through equirectangular pixel position (px, py) of a W x H image.
Eigen::Vector3d equirectDirection(int width, int height, double px, double py);

/// Equirectangular panorama resampled from a cube map: rgb bilinear, depth and labels
/// nearest (whatever the cube map holds). Depth is euclidean only if the cube's is.
Frame equirectFromCubeMap(const CubeMap& cube, int width, int height);

/// Renders an equirectangular panorama (width x height, e.g. 2048 x 1024) at `centre`
/// through a cube map of side `faceSize` (0 = width / 4). Depth is euclidean (metres).
Frame renderEquirect(Renderer& renderer, const Eigen::Vector3d& centre, int width, int height,
                     const RenderSettings& settings, int faceSize = 0);

/// The 3x3 rotation of a 4x4 connectivity pose (camera-to-world).
Eigen::Matrix3d poseRotation(const Eigen::Matrix4d& pose);
/// The pose rotation we propose for generated viewpoints: camera x = world -x, y = world -z
/// (down), z = world -y, i.e. rows (-1 0 0), (0 0 -1), (0 -1 0). Makes Matterport's face
/// semantics hold (0 up, 1 heading 0, 2 heading 90, 3 heading 180, 4 heading 270, 5 down).
Eigen::Matrix3d skyboxCanonicalRotation();

/// MatterSim's GL cube face (GL_TEXTURE_CUBE_MAP_POSITIVE_X + value) of skybox image k.
int skyboxGlFace(int k);
/// Cube-map texture direction (not normalised) of GL face `glFace` (0 +X, 1 -X, 2 +Y,
/// 3 -Y, 4 +Z, 5 -Z) at (sc, tc) in [-1, 1] (OpenGL spec table "selection of cube map
/// images", inverted).
Eigen::Vector3d glCubeDirection(int glFace, double sc, double tc);
/// World direction (not normalised) that MatterSim shows at pixel position (px, py) of
/// skybox face k (size N, rows top to bottom), for a pose rotation R: -R dirGL.
Eigen::Vector3d skyboxFaceDirection(int k, const Eigen::Matrix3d& rotation, int size, double px, double py);

/// The six Matterport skybox faces of one viewpoint.
struct Skybox {
  int size = 0;                    ///< face side, pixels
  std::array<ImageRGB, 6> faces;   ///< skybox0..5 (`_sami` images)
  std::array<DepthMap, 6> depth;   ///< euclidean metres, when rendered with depth
};

/// Resamples skybox faces of side `size` from a cube map (bilinear RGB, nearest depth).
/// Exact (up to float rounding) when the rotation is axis-aligned and cube.size == size.
Skybox skyboxFromCubeMap(const CubeMap& cube, const Eigen::Matrix3d& rotation, int size);
/// Renders the skybox of a viewpoint: camera centre = pose translation, faces of side
/// `size` (Matterport: 1024). `settings` as for renderCubeMap (depth -> euclidean).
Skybox renderSkybox(Renderer& renderer, const Eigen::Matrix4d& pose, int size, const RenderSettings& settings);
/// The 3072 x 512 `_skybox_small` image: each face area-resized to `smallSize`, side by side.
ImageRGB skyboxSmall(const Skybox& skybox, int smallSize = 512);
/// The file names writeSkybox writes for `pano` (relative to the folder).
std::vector<std::string> skyboxFileNames(const std::string& pano, bool depth);
/// Writes `<pano>_skybox<k>_sami.jpg`, `<pano>_skybox_small.jpg` and, with depth,
/// `<pano>_skybox_depth_small.png` (0.25 mm units) into `dir`, atomically.
void writeSkybox(const std::string& dir, const std::string& pano, const Skybox& skybox, int jpegQuality = 95);

}  // namespace justask::renderer
