#include "justask/renderer/panorama.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"

namespace justask::renderer {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg30 = kPi / 6.0;

using Vec = Eigen::Vector3d;

/// Summed in axis order (the results feed pixel positions; kept independent of Eigen's reduction order).
double dot(const Vec& a, const Vec& b) { return a.x() * b.x() + a.y() * b.y() + a.z() * b.z(); }

/// Exact bases (forward, right, up) of the cube faces; cameraBasis() of cubeFacePose() gives
/// the same up to 1e-16.
struct FaceBasis {
  Vec f, r, u;
};
const FaceBasis kFaceBasis[6] = {
    {{1, 0, 0}, {0, -1, 0}, {0, 0, 1}},    // +x: heading 90
    {{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}},    // -x: heading 270
    {{0, 1, 0}, {1, 0, 0}, {0, 0, 1}},     // +y: heading 0
    {{0, -1, 0}, {-1, 0, 0}, {0, 0, 1}},   // -y: heading 180
    {{0, 0, 1}, {1, 0, 0}, {0, -1, 0}},    // +z: elevation +90
    {{0, 0, -1}, {1, 0, 0}, {0, 1, 0}},    // -z: elevation -90
};

void checkSize(int w, int h, const char* what) {
  if (w <= 0 || h <= 0) {
    throw InvalidArgument(std::string(what) + " size must be positive, got " + std::to_string(w) + "x" +
                          std::to_string(h));
  }
  if (w > 16384 || h > 16384) {
    throw InvalidArgument(std::string(what) + " size at most 16384, got " + std::to_string(w) + "x" +
                          std::to_string(h));
  }
}

}  // namespace

std::vector<CameraPose> discretizedViewPoses(const Eigen::Vector3d& centre) {
  std::vector<CameraPose> poses(36);
  for (int i = 0; i < 36; ++i) {
    poses[size_t(i)] = CameraPose{centre, (i % 12) * kDeg30, (i / 12 - 1) * kDeg30};
  }
  return poses;
}

std::vector<Frame> renderDiscretizedViews(Renderer& renderer, const Eigen::Vector3d& centre,
                                          const RenderSettings& settings) {
  settings.validate();
  return renderer.renderMany(discretizedViewPoses(centre), settings);
}

CameraPose cubeFacePose(CubeFace face, const Eigen::Vector3d& centre) {
  switch (face) {
    case CubeFace::PosX: return {centre, kPi / 2, 0};
    case CubeFace::NegX: return {centre, 3 * kPi / 2, 0};
    case CubeFace::PosY: return {centre, 0, 0};
    case CubeFace::NegY: return {centre, kPi, 0};
    case CubeFace::PosZ: return {centre, 0, kPi / 2};
    case CubeFace::NegZ: return {centre, 0, -kPi / 2};
  }
  return {centre, 0, 0};
}

Frame CubeMap::face(CubeFace f) const {
  const Frame& src = faces[size_t(f)];
  if (border == 0) return src;
  const int m = size + 2 * border;
  Frame out;
  auto rowCopy = [&](const auto& from, auto& to, size_t channels) {
    if (from.empty()) return;
    to.resize(size_t(size) * size_t(size) * channels);
    for (int yy = 0; yy < size; ++yy) {
      const size_t s = (size_t(yy + border) * size_t(m) + size_t(border)) * channels;
      std::copy(from.begin() + long(s), from.begin() + long(s + size_t(size) * channels),
                to.begin() + long(size_t(yy) * size_t(size) * channels));
    }
  };
  if (!src.rgb.data.empty()) {
    out.rgb.width = out.rgb.height = size;
    rowCopy(src.rgb.data, out.rgb.data, 3);
  }
  if (!src.depth.data.empty()) {
    out.depth.width = out.depth.height = size;
    rowCopy(src.depth.data, out.depth.data, 1);
  }
  if (!src.labels.category.empty()) {
    out.labels.width = out.labels.height = size;
    rowCopy(src.labels.category, out.labels.category, 1);
    rowCopy(src.labels.instance, out.labels.instance, 1);
  }
  return out;
}

CubeMap renderCubeMap(Renderer& renderer, const Eigen::Vector3d& centre, int size, const RenderSettings& settings,
                      int border) {
  checkSize(size, size, "cube face");
  if (border < 0 || border > size) throw InvalidArgument("cube border must be in [0, size], got " + std::to_string(border));
  RenderSettings s = settings;
  const int m = size + 2 * border;
  s.width = s.height = m;
  s.vfov = 2.0 * std::atan(double(m) / double(size));
  s.validate();
  std::vector<CameraPose> poses;
  for (int f = 0; f < 6; ++f) poses.push_back(cubeFacePose(CubeFace(f), centre));
  std::vector<Frame> frames = renderer.renderMany(poses, s);
  if (frames.size() != 6) throw Error("renderer returned " + std::to_string(frames.size()) + " cube faces, expected 6");
  CubeMap cube;
  cube.size = size;
  cube.border = border;
  cube.euclidean = settings.euclideanDepth;
  for (int f = 0; f < 6; ++f) cube.faces[size_t(f)] = std::move(frames[size_t(f)]);
  return cube;
}

CubeFace cubeFaceOf(const Vec& d, double& px, double& py) {  // px, py: normalised right / up
  const double ax = std::abs(d[0]), ay = std::abs(d[1]), az = std::abs(d[2]);
  CubeFace face;
  if (ax >= ay && ax >= az) {
    face = d[0] >= 0 ? CubeFace::PosX : CubeFace::NegX;
  } else if (ay >= az) {
    face = d[1] >= 0 ? CubeFace::PosY : CubeFace::NegY;
  } else {
    face = d[2] >= 0 ? CubeFace::PosZ : CubeFace::NegZ;
  }
  const FaceBasis& b = kFaceBasis[int(face)];
  const double fw = dot(d, b.f);
  const double nx = dot(d, b.r) / fw, ny = dot(d, b.u) / fw;
  px = nx;
  py = ny;
  return face;
}

namespace {

/// Face and padded continuous pixel position of `dir`.
void cubePixel(const CubeMap& cube, const Vec& dir, int& face, double& x, double& y) {
  double nx = 0, ny = 0;
  face = int(cubeFaceOf(dir, nx, ny));
  const double half = 0.5 * double(cube.size);
  x = (nx + 1.0) * half + double(cube.border);
  y = (1.0 - ny) * half + double(cube.border);
}

}  // namespace

Eigen::Vector3f sampleCubeRgb(const CubeMap& cube, const Vec& dir) {
  int face = 0;
  double x = 0, y = 0;
  cubePixel(cube, dir, face, x, y);
  const ImageRGB& img = cube.faces[size_t(face)].rgb;
  if (img.data.empty()) throw InvalidArgument("cube map has no RGB");
  const int m = img.width;
  const double fx = x - 0.5, fy = y - 0.5;
  int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const double wx = fx - x0, wy = fy - y0;
  auto cl = [m](int v) { return std::min(std::max(v, 0), m - 1); };
  const int xa = cl(x0), xb = cl(x0 + 1), ya = cl(y0), yb = cl(y0 + 1);
  Eigen::Vector3f out = Eigen::Vector3f::Zero();
  for (int c = 0; c < 3; ++c) {
    const double v = (1 - wy) * ((1 - wx) * img.at(xa, ya)[c] + wx * img.at(xb, ya)[c]) +
                     wy * ((1 - wx) * img.at(xa, yb)[c] + wx * img.at(xb, yb)[c]);
    out[c] = float(v);
  }
  return out;
}

size_t nearestCubeTexel(const CubeMap& cube, const Vec& dir, int& face) {
  double x = 0, y = 0;
  cubePixel(cube, dir, face, x, y);
  const int m = cube.size + 2 * cube.border;
  const int ix = std::min(std::max(int(std::floor(x)), 0), m - 1);
  const int iy = std::min(std::max(int(std::floor(y)), 0), m - 1);
  return size_t(iy) * size_t(m) + size_t(ix);
}

Vec equirectDirection(int width, int height, double px, double py) {
  const double h = 2.0 * kPi * px / double(width);
  const double e = kPi / 2.0 - kPi * py / double(height);
  return {std::sin(h) * std::cos(e), std::cos(h) * std::cos(e), std::sin(e)};
}

namespace {

/// Fills `out` (width x height, members as the cube holds) from per-pixel directions.
template <typename DirFn>
void resampleFromCube(const CubeMap& cube, int width, int height, DirFn dirOf, ImageRGB* rgb, DepthMap* depth,
                      LabelMap* labels) {
  const bool haveRgb = rgb && !cube.faces[0].rgb.data.empty();
  const bool haveDepth = depth && !cube.faces[0].depth.data.empty();
  const bool haveLabels = labels && !cube.faces[0].labels.category.empty();
  const size_t n = size_t(width) * size_t(height);
  if (haveRgb) {
    rgb->width = width;
    rgb->height = height;
    rgb->data.assign(n * 3, 0);
  }
  if (haveDepth) {
    depth->width = width;
    depth->height = height;
    depth->data.assign(n, 0.0f);
  }
  if (haveLabels) {
    labels->width = width;
    labels->height = height;
    labels->category.assign(n, 0);
    labels->instance.assign(n, -1);
  }
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      const Vec d = dirOf(c + 0.5, r + 0.5);
      const size_t i = size_t(r) * size_t(width) + size_t(c);
      if (haveRgb) {
        const auto v = sampleCubeRgb(cube, d);
        for (int k = 0; k < 3; ++k) {
          rgb->data[3 * i + size_t(k)] = uint8_t(std::lround(std::min(255.0f, std::max(0.0f, v[k]))));
        }
      }
      if (haveDepth || haveLabels) {
        int face = 0;
        const size_t t = nearestCubeTexel(cube, d, face);
        const Frame& f = cube.faces[size_t(face)];
        if (haveDepth) depth->data[i] = f.depth.data[t];
        if (haveLabels) {
          labels->category[i] = f.labels.category[t];
          labels->instance[i] = f.labels.instance[t];
        }
      }
    }
  }
}

}  // namespace

Frame equirectFromCubeMap(const CubeMap& cube, int width, int height) {
  checkSize(width, height, "equirectangular image");
  Frame out;
  resampleFromCube(
      cube, width, height, [&](double px, double py) { return equirectDirection(width, height, px, py); }, &out.rgb,
      &out.depth, &out.labels);
  return out;
}

Frame renderEquirect(Renderer& renderer, const Eigen::Vector3d& centre, int width, int height,
                     const RenderSettings& settings, int faceSize) {
  checkSize(width, height, "equirectangular image");
  RenderSettings s = settings;
  s.euclideanDepth = true;
  const int n = faceSize > 0 ? faceSize : std::max(1, (width + 3) / 4);
  const CubeMap cube = renderCubeMap(renderer, centre, n, s, 1);
  return equirectFromCubeMap(cube, width, height);
}

Eigen::Matrix3d poseRotation(const Eigen::Matrix4d& pose) { return pose.topLeftCorner<3, 3>(); }

Eigen::Matrix3d skyboxCanonicalRotation() {
  Eigen::Matrix3d r;
  r << -1, 0, 0, 0, 0, -1, 0, -1, 0;
  return r;
}

int skyboxGlFace(int k) {
  static const int kFace[6] = {2, 4, 0, 5, 1, 3};  // +Y, +Z, +X, -Z, -X, -Y
  if (k < 0 || k > 5) throw InvalidArgument("skybox face must be in [0, 5], got " + std::to_string(k));
  return kFace[k];
}

Vec glCubeDirection(int glFace, double sc, double tc) {
  switch (glFace) {
    case 0: return {1, -tc, -sc};   // +X: sc = -rz, tc = -ry
    case 1: return {-1, -tc, sc};   // -X: sc = +rz, tc = -ry
    case 2: return {sc, 1, tc};     // +Y: sc = +rx, tc = +rz
    case 3: return {sc, -1, -tc};   // -Y: sc = +rx, tc = -rz
    case 4: return {sc, -tc, 1};    // +Z: sc = +rx, tc = -ry
    case 5: return {-sc, -tc, -1};  // -Z: sc = -rx, tc = -ry
    default: break;
  }
  throw InvalidArgument("GL cube face must be in [0, 5], got " + std::to_string(glFace));
}

Vec skyboxFaceDirection(int k, const Eigen::Matrix3d& r, int size, double px, double py) {
  const double sc = 2.0 * px / double(size) - 1.0, tc = 2.0 * py / double(size) - 1.0;
  const Vec d = glCubeDirection(skyboxGlFace(k), sc, tc);
  return {-dot(r.row(0).transpose(), d), -dot(r.row(1).transpose(), d), -dot(r.row(2).transpose(), d)};
}

Skybox skyboxFromCubeMap(const CubeMap& cube, const Eigen::Matrix3d& rotation, int size) {
  checkSize(size, size, "skybox face");
  Skybox sky;
  sky.size = size;
  for (int k = 0; k < 6; ++k) {
    resampleFromCube(
        cube, size, size, [&](double px, double py) { return skyboxFaceDirection(k, rotation, size, px, py); },
        &sky.faces[size_t(k)], &sky.depth[size_t(k)], nullptr);
  }
  return sky;
}

Skybox renderSkybox(Renderer& renderer, const Eigen::Matrix4d& pose, int size, const RenderSettings& settings) {
  RenderSettings s = settings;
  s.euclideanDepth = true;
  const CubeMap cube = renderCubeMap(renderer, pose.topRightCorner<3, 1>(), size, s, 1);
  return skyboxFromCubeMap(cube, poseRotation(pose), size);
}

ImageRGB skyboxSmall(const Skybox& sky, int smallSize) {
  checkSize(smallSize, smallSize, "small skybox face");
  ImageRGB out;
  out.width = 6 * smallSize;
  out.height = smallSize;
  out.data.assign(size_t(out.width) * size_t(out.height) * 3, 0);
  cv::Mat dst(out.height, out.width, CV_8UC3, out.data.data());
  for (int k = 0; k < 6; ++k) {
    const ImageRGB& f = sky.faces[size_t(k)];
    if (f.data.empty()) throw InvalidArgument("skybox has no RGB faces");
    cv::Mat src(f.height, f.width, CV_8UC3, const_cast<uint8_t*>(f.data.data()));
    cv::Mat roi = dst(cv::Rect(k * smallSize, 0, smallSize, smallSize));
    if (f.width == smallSize && f.height == smallSize) {
      src.copyTo(roi);
    } else {
      cv::resize(src, roi, cv::Size(smallSize, smallSize), 0, 0, cv::INTER_AREA);
    }
  }
  return out;
}

std::vector<std::string> skyboxFileNames(const std::string& pano, bool depth) {
  std::vector<std::string> names;
  for (int k = 0; k < 6; ++k) names.push_back(pano + "_skybox" + std::to_string(k) + "_sami.jpg");
  names.push_back(pano + "_skybox_small.jpg");
  if (depth) names.push_back(pano + "_skybox_depth_small.png");
  return names;
}

void writeSkybox(const std::string& dir, const std::string& pano, const Skybox& sky, int jpegQuality) {
  for (int k = 0; k < 6; ++k) {
    writeImage(joinPath(dir, pano + "_skybox" + std::to_string(k) + "_sami.jpg"), sky.faces[size_t(k)], jpegQuality);
  }
  if (!sky.depth[0].data.empty()) {
    // 0.25 mm units = 4x the millimetres that writeDepthPng stores; nearest-texel downsizing.
    const int s = 512;
    DepthMap d;
    d.width = 6 * s;
    d.height = s;
    d.data.assign(size_t(d.width) * size_t(d.height), 0.0f);
    for (int k = 0; k < 6; ++k) {
      const DepthMap& f = sky.depth[size_t(k)];
      for (int y = 0; y < s; ++y) {
        const int sy = std::min(f.height - 1, int((y + 0.5) * f.height / s));
        for (int x = 0; x < s; ++x) {
          const int sx = std::min(f.width - 1, int((x + 0.5) * f.width / s));
          d.data[size_t(y) * size_t(d.width) + size_t(k * s + x)] = 4.0f * f.data[size_t(sy) * size_t(f.width) + size_t(sx)];
        }
      }
    }
    writeDepthPng(joinPath(dir, pano + "_skybox_depth_small.png"), d);
  }
  // Written last: its presence marks a complete skybox.
  writeImage(joinPath(dir, pano + "_skybox_small.jpg"), skyboxSmall(sky), jpegQuality);
}

}  // namespace justask::renderer
