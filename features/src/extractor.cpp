#include "justask/features/extractor.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "onnx_check.h"

namespace justask::features {
namespace {

std::string shapeString(const cv::Mat& m) {
  std::ostringstream s;
  s << "[";
  for (int i = 0; i < m.dims; ++i) s << (i ? ", " : "") << m.size[i];
  s << "]";
  return s.str();
}

void requireFile(const std::string& path, const char* what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw IoError(std::string("cannot open ") + what + " file '" + path + "': " +
                  (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
}

void validate(const ExtractorOptions& o) {
  if (o.model.empty()) throw InvalidArgument("feature extractor: no model file given");
  if (o.batch < 1)
    throw InvalidArgument("feature extractor: batch must be at least 1, got " + std::to_string(o.batch));
  if (o.threads < 0)
    throw InvalidArgument("feature extractor: threads must be 0 (all cores) or more, got " +
                          std::to_string(o.threads));
  if (o.pre.resize < 0 || o.pre.crop < 0)
    throw InvalidArgument("feature extractor: resize and crop must be 0 (none) or positive");
  for (int c = 0; c < 3; ++c)
    if (!(std::isfinite(o.pre.std[size_t(c)]) && o.pre.std[size_t(c)] != 0.0f))
      throw InvalidArgument("feature extractor: std must be finite and non-zero in every channel");
}

}  // namespace

struct FeatureExtractor::Impl {
  ExtractorOptions options;
  cv::dnn::Net net;
  int dim = 0;
  std::array<std::array<float, 256>, 3> lut{};  // [net channel][8-bit value] -> input value

  /// Resize and crop one image; returns an 8-bit RGB Mat (possibly a view of `image`).
  cv::Mat prepare(const renderer::ImageRGB& image, size_t index) const {
    if (image.width <= 0 || image.height <= 0 ||
        image.data.size() != size_t(image.width) * size_t(image.height) * 3)
      throw InvalidArgument("feature extractor: image " + std::to_string(index) + " is empty or malformed (" +
                            std::to_string(image.width) + " x " + std::to_string(image.height) + ", " +
                            std::to_string(image.data.size()) + " bytes)");
    cv::Mat m(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.data.data()));
    const Preprocess& p = options.pre;
    if (p.resize > 0) {
      // torchvision Resize(int): the shorter side becomes `resize`, the longer one truncated.
      int w = image.width, h = image.height;
      if (w <= h) {
        h = int(int64_t(p.resize) * h / w);
        w = p.resize;
      } else {
        w = int(int64_t(p.resize) * w / h);
        h = p.resize;
      }
      if (w != image.width || h != image.height) {
        cv::Mat r;
        const bool down = w < image.width || h < image.height;
        cv::resize(m, r, cv::Size(w, h), 0, 0, down ? cv::INTER_AREA : cv::INTER_LINEAR);
        m = r;
      }
    }
    if (p.crop > 0) {
      if (m.cols < p.crop || m.rows < p.crop)
        throw InvalidArgument("feature extractor: image " + std::to_string(index) + " is " +
                              std::to_string(m.cols) + " x " + std::to_string(m.rows) +
                              " after resizing, smaller than the crop " + std::to_string(p.crop));
      // torchvision CenterCrop: offsets rounded half to even (Python's round).
      const int x = int(std::nearbyint((m.cols - p.crop) / 2.0));
      const int y = int(std::nearbyint((m.rows - p.crop) / 2.0));
      m = m(cv::Rect(x, y, p.crop, p.crop));
    }
    return m;
  }

  /// Writes the net input [n, 3, h, w] of prepared images (all of one size) to dst.
  void fillBlob(const std::vector<cv::Mat>& prepared, float* dst) const {
    const int n = int(prepared.size());
    const int h = prepared[0].rows, w = prepared[0].cols;
    const size_t plane = size_t(h) * size_t(w);
    for (int i = 0; i < n; ++i) {
      const cv::Mat& m = prepared[size_t(i)];
      if (m.rows != h || m.cols != w)
        throw InvalidArgument("feature extractor: images of one batch differ in size after preprocessing (" +
                              std::to_string(w) + " x " + std::to_string(h) + " and " +
                              std::to_string(m.cols) + " x " + std::to_string(m.rows) +
                              "); set a crop or give images of one size");
      float* c0 = dst + size_t(i) * 3 * plane;
      float* c1 = c0 + plane;
      float* c2 = c1 + plane;
      const int s0 = options.pre.bgr ? 2 : 0, s2 = options.pre.bgr ? 0 : 2;
      for (int y = 0; y < h; ++y) {
        const uint8_t* row = m.ptr<uint8_t>(y);
        const size_t o = size_t(y) * size_t(w);
        for (int x = 0; x < w; ++x) {
          const uint8_t* px = row + size_t(x) * 3;
          c0[o + size_t(x)] = lut[0][px[s0]];
          c1[o + size_t(x)] = lut[1][px[1]];
          c2[o + size_t(x)] = lut[2][px[s2]];
        }
      }
    }
  }

  /// Forward pass on `count` prepared images; appends count * dim floats to `out`
  /// (or, when dim is 0, checks the output shape and sets dim).
  void run(const std::vector<cv::Mat>& prepared, std::vector<float>& out) {
    const int n = int(prepared.size());
    const int h = prepared[0].rows, w = prepared[0].cols;
    const int sizes[4] = {n, 3, h, w};
    cv::Mat blob(4, sizes, CV_32F);
    fillBlob(prepared, blob.ptr<float>());
    runBlob(blob, n, h, w, out);
  }

  /// Forward pass on a [n, 3, h, w] float blob; appends n * dim floats to `out`.
  void runBlob(const cv::Mat& blob, int n, int h, int w, std::vector<float>& out) {
    cv::Mat result;
    try {
      net.setInput(blob);
      result = net.forward(options.outputLayer);
    } catch (const cv::Exception& e) {
      throw InvalidArgument("feature extractor: model '" + options.model + "': the forward pass on a [" +
                            std::to_string(n) + ", 3, " + std::to_string(h) + ", " + std::to_string(w) +
                            "] input failed: " + e.what());
    }
    const bool vectorShape = (result.dims == 2 || (result.dims == 4 && result.size[2] == 1 && result.size[3] == 1));
    if (!vectorShape || result.size[0] != n || result.size[1] <= 0 || (dim != 0 && result.size[1] != dim))
      throw InvalidArgument("feature extractor: model '" + options.model + "': output " +
                            (options.outputLayer.empty() ? std::string("(default)") : "'" + options.outputLayer + "'") +
                            " has shape " + shapeString(result) + " for a batch of " + std::to_string(n) +
                            " images; expected one vector per image, [" + std::to_string(n) + ", D] or [" +
                            std::to_string(n) + ", D, 1, 1]" +
                            (dim != 0 ? " with D = " + std::to_string(dim) : std::string()));
    if (result.depth() != CV_32F) result.convertTo(result, CV_32F);
    if (!result.isContinuous()) result = result.clone();
    if (dim == 0) dim = result.size[1];
    const float* r = result.ptr<float>();
    out.insert(out.end(), r, r + size_t(n) * size_t(dim));
  }
};

FeatureExtractor::FeatureExtractor(const ExtractorOptions& options) : impl_(std::make_unique<Impl>()) {
  validate(options);
  Impl& im = *impl_;
  im.options = options;
  requireFile(options.model, "model");
  if (!options.weights.empty()) requireFile(options.weights, "weights");

  cv::setNumThreads(options.threads == 0 ? -1 : options.threads);
  if (lowerExtension(options.model) == ".onnx") checkOnnxTensors(options.model);
  try {
    im.net = cv::dnn::readNet(options.model, options.weights);
  } catch (const cv::Exception& e) {
    throw FormatError(options.model, "OpenCV DNN could not read the model", e.what());
  }
  if (im.net.empty()) throw FormatError(options.model, "OpenCV DNN could not read the model", "the network is empty");
  im.net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  im.net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);

  // OpenCV 4.x names the layer of an ONNX node by its output tensor, "onnx_node_output_0!<tensor>"
  // (a graph output keeps its plain name): accept the tensor name users know.
  if (!options.outputLayer.empty() && im.net.getLayerId(options.outputLayer) < 0 &&
      im.net.getLayerId("onnx_node_output_0!" + options.outputLayer) >= 0)
    im.options.outputLayer = "onnx_node_output_0!" + options.outputLayer;
  if (!im.options.outputLayer.empty() && im.net.getLayerId(im.options.outputLayer) < 0) {
    const std::vector<std::string> names = im.net.getLayerNames();
    // The last layers are the likeliest outputs: show the first few and the last few.
    std::string list;
    for (size_t i = 0; i < names.size(); ++i) {
      if (names.size() > 8 && i >= 4 && i < names.size() - 4) {
        if (i == 4) list += ", ...";
        continue;
      }
      list += (list.empty() ? "'" : ", '") + names[i] + "'";
    }
    throw InvalidArgument("feature extractor: model '" + options.model + "' has no layer '" + options.outputLayer +
                          "' (" + std::to_string(names.size()) + " layers: " + list + ")");
  }

  const Preprocess& p = options.pre;
  for (int c = 0; c < 3; ++c)
    for (int v = 0; v < 256; ++v)
      im.lut[size_t(c)][size_t(v)] = (float(v) * p.scale - p.mean[size_t(c)]) / p.std[size_t(c)];

  // Probe: zero images (after preprocessing) of the net's input size, a batch of 2 when batches
  // hold 2 or more, so that a batch dimension folded into the features shows.
  const int side = p.crop > 0 ? p.crop : (p.resize > 0 ? p.resize : 224);
  const int probeN = std::min(options.batch, 2);
  std::vector<cv::Mat> probe(size_t(probeN), cv::Mat::zeros(side, side, CV_8UC3));
  std::vector<float> out;
  im.run(probe, out);
}

FeatureExtractor::~FeatureExtractor() = default;

int FeatureExtractor::dim() const { return impl_->dim; }

const ExtractorOptions& FeatureExtractor::options() const { return impl_->options; }

std::vector<float> FeatureExtractor::inputTensor(const std::vector<renderer::ImageRGB>& images, int& height,
                                                  int& width) const {
  if (images.empty()) throw InvalidArgument("feature extractor: no images");
  std::vector<cv::Mat> prepared;
  for (size_t i = 0; i < images.size(); ++i) prepared.push_back(impl_->prepare(images[i], i));
  height = prepared[0].rows;
  width = prepared[0].cols;
  std::vector<float> blob(prepared.size() * 3 * size_t(height) * size_t(width));
  impl_->fillBlob(prepared, blob.data());
  return blob;
}

std::vector<float> FeatureExtractor::forwardTensor(const float* input, int n, int height, int width) {
  if (n <= 0 || height <= 0 || width <= 0) throw InvalidArgument("feature extractor: empty input tensor");
  const int sizes[4] = {n, 3, height, width};
  const cv::Mat blob(4, sizes, CV_32F, const_cast<float*>(input));
  std::vector<float> out;
  impl_->runBlob(blob, n, height, width, out);
  return out;
}

std::vector<float> FeatureExtractor::extract(const std::vector<renderer::ImageRGB>& images) {
  std::vector<float> out;
  out.reserve(images.size() * size_t(impl_->dim));
  const size_t batch = size_t(impl_->options.batch);
  std::vector<cv::Mat> prepared;
  for (size_t start = 0; start < images.size(); start += batch) {
    const size_t end = std::min(images.size(), start + batch);
    prepared.clear();
    for (size_t i = start; i < end; ++i) prepared.push_back(impl_->prepare(images[i], i));
    impl_->run(prepared, out);
  }
  return out;
}

}  // namespace justask::features
