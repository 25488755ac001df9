#pragma once
// Rendered images and their files: RGB (PNG / JPEG), depth (float metres, or 16-bit
// millimetre PNG as Matterport's depth skyboxes), semantic ids.

#include <cstdint>
#include <string>
#include <vector>

namespace justask::renderer {

/// 8-bit RGB, rows top to bottom.
struct ImageRGB {
  int width = 0, height = 0;
  std::vector<uint8_t> data;  ///< width * height * 3
  uint8_t* at(int x, int y) { return &data[(size_t(y) * size_t(width) + size_t(x)) * 3]; }
  const uint8_t* at(int x, int y) const { return &data[(size_t(y) * size_t(width) + size_t(x)) * 3]; }
};

/// Depth in metres per pixel; 0 where nothing was hit.
struct DepthMap {
  int width = 0, height = 0;
  std::vector<float> data;
};

/// Semantic ids per pixel: mpcat40 category (0 = void / nothing) and object instance (-1).
struct LabelMap {
  int width = 0, height = 0;
  std::vector<int32_t> category;
  std::vector<int32_t> instance;
};

/// One rendered view; members not requested by the settings are empty.
struct Frame {
  ImageRGB rgb;
  DepthMap depth;
  LabelMap labels;
};

/// Writes PNG or JPEG (by extension; JPEG quality 0..100). Atomic. Throws IoError.
void writeImage(const std::string& path, const ImageRGB& image, int jpegQuality = 95);
/// The image encoded in memory as ".png" (fast compression) or ".jpg" (`jpegQuality`).
std::string encodeImage(const ImageRGB& image, const std::string& ext, int jpegQuality = 90);
/// Reads a PNG / JPEG as RGB. Throws IoError naming the file.
ImageRGB readImage(const std::string& path);
/// Depth as a 16-bit PNG in millimetres (0 = no hit; clipped at 65.535 m). Atomic.
void writeDepthPng(const std::string& path, const DepthMap& depth);
/// Reads a 16-bit millimetre depth PNG back into metres.
DepthMap readDepthPng(const std::string& path);
/// Semantic categories as a colour image with the mpcat40 display colours.
ImageRGB colorizeLabels(const LabelMap& labels);

/// Mean absolute difference per channel, 0..255. Sizes must match (InvalidArgument).
double meanAbsoluteError(const ImageRGB& a, const ImageRGB& b);

}  // namespace justask::renderer
