#include "justask/renderer/image.h"

#include <cmath>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/scene/mpcat40.h"

namespace justask::renderer {

namespace {

std::string extensionOf(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

void writeEncoded(const std::string& path, const cv::Mat& mat, const std::vector<int>& params) {
  std::string ext = extensionOf(path);
  if (ext == ".jpeg") ext = ".jpg";
  if (ext != ".png" && ext != ".jpg") throw InvalidArgument(path + ": images are written as .png or .jpg");
  std::vector<uchar> bytes;
  if (!cv::imencode(ext, mat, bytes, params)) throw IoError(path + ": could not encode the image");
  writeFileAtomic(path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace

void writeImage(const std::string& path, const ImageRGB& image, int jpegQuality) {
  if (image.width <= 0 || image.height <= 0 || image.data.size() != size_t(image.width) * size_t(image.height) * 3) {
    throw InvalidArgument(path + ": image has no pixels or a wrong buffer size");
  }
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  writeEncoded(path, bgr, {cv::IMWRITE_JPEG_QUALITY, jpegQuality});
}

std::string encodeImage(const ImageRGB& image, const std::string& ext, int jpegQuality) {
  if (image.width <= 0 || image.height <= 0 || image.data.size() != size_t(image.width) * size_t(image.height) * 3) {
    throw InvalidArgument("encodeImage: image has no pixels or a wrong buffer size");
  }
  if (ext != ".png" && ext != ".jpg") throw InvalidArgument("encodeImage: format must be .png or .jpg, got '" + ext + "'");
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<uint8_t> bytes;
  std::vector<int> params;
  if (ext == ".jpg") params = {cv::IMWRITE_JPEG_QUALITY, jpegQuality};
  else params = {cv::IMWRITE_PNG_COMPRESSION, 1};
  if (!cv::imencode(ext, bgr, bytes, params)) throw Error("encodeImage: cannot encode " + ext);
  return std::string(bytes.begin(), bytes.end());
}

ImageRGB readImage(const std::string& path) {
  cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  if (bgr.empty()) throw IoError(path + ": cannot read image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  ImageRGB out;
  out.width = rgb.cols;
  out.height = rgb.rows;
  out.data.assign(rgb.data, rgb.data + size_t(rgb.cols) * size_t(rgb.rows) * 3);
  return out;
}

void writeDepthPng(const std::string& path, const DepthMap& depth) {
  if (depth.width <= 0 || depth.height <= 0 || depth.data.size() != size_t(depth.width) * size_t(depth.height)) {
    throw InvalidArgument(path + ": depth map has no pixels or a wrong buffer size");
  }
  cv::Mat mm(depth.height, depth.width, CV_16UC1);
  for (int y = 0; y < depth.height; ++y) {
    for (int x = 0; x < depth.width; ++x) {
      const float d = depth.data[size_t(y) * size_t(depth.width) + size_t(x)];
      const double v = std::isfinite(d) && d > 0 ? std::round(double(d) * 1000.0) : 0.0;
      mm.at<uint16_t>(y, x) = uint16_t(std::min(65535.0, v));
    }
  }
  if (extensionOf(path) != ".png") throw InvalidArgument(path + ": depth is written as 16-bit .png");
  writeEncoded(path, mm, {});
}

DepthMap readDepthPng(const std::string& path) {
  cv::Mat mm = cv::imread(path, cv::IMREAD_ANYDEPTH);
  if (mm.empty()) throw IoError(path + ": cannot read depth image");
  if (mm.type() != CV_16UC1) throw FormatError(path, "", "expected a 16-bit single-channel PNG");
  DepthMap d;
  d.width = mm.cols;
  d.height = mm.rows;
  d.data.resize(size_t(mm.cols) * size_t(mm.rows));
  for (int y = 0; y < mm.rows; ++y) {
    for (int x = 0; x < mm.cols; ++x) d.data[size_t(y) * size_t(mm.cols) + size_t(x)] = float(mm.at<uint16_t>(y, x)) / 1000.0f;
  }
  return d;
}

ImageRGB colorizeLabels(const LabelMap& labels) {
  ImageRGB out;
  out.width = labels.width;
  out.height = labels.height;
  out.data.resize(size_t(labels.width) * size_t(labels.height) * 3);
  const auto& table = scene::mpcat40();
  for (size_t i = 0; i < labels.category.size(); ++i) {
    const int c = labels.category[i];
    const auto& col = (c >= 0 && c < scene::kMpcat40Count) ? table[size_t(c)].color : table[41].color;
    for (int k = 0; k < 3; ++k) out.data[3 * i + size_t(k)] = col[size_t(k)];
  }
  return out;
}

double meanAbsoluteError(const ImageRGB& a, const ImageRGB& b) {
  if (a.width != b.width || a.height != b.height || a.data.size() != b.data.size()) {
    throw InvalidArgument("meanAbsoluteError: image sizes differ");
  }
  if (a.data.empty()) return 0.0;
  double sum = 0;
  for (size_t i = 0; i < a.data.size(); ++i) sum += std::abs(int(a.data[i]) - int(b.data[i]));
  return sum / double(a.data.size());
}

}  // namespace justask::renderer
