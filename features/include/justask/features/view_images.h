#pragma once
// The 36 discretized views of every viewpoint of a dataset, rendered once and kept as RGB
// bytes: the input of end-to-end training, where the CNN runs (and may learn) inside the
// agent's rollout instead of being read from a precomputed feature store.

#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "justask/renderer/renderer.h"

namespace justask::features {

struct ViewImageOptions {
  std::string dataset;             ///< DIR/scans/<scan>/<scan>.glb and DIR/connectivity/
  std::vector<std::string> scans;  ///< empty = DIR/connectivity/scans.txt
  int size = 112;                  ///< square views, pixels
  double vfovDeg = 60;             ///< vertical field of view, degrees
  int renderThreads = 0;           ///< Embree threads, 0 = all cores
  renderer::Backend backend = renderer::Backend::Auto;
  bool progress = true;
};

/// Views as bytes: for viewpoint row i, 36 views (the R2R order: elevation -30, 0, +30 degrees,
/// 12 headings each) of size x size x 3 RGB, row-major.
class ViewImageSet {
 public:
  int size() const { return size_; }
  std::size_t viewpoints() const { return index_.size(); }
  std::size_t bytesPerViewpoint() const { return std::size_t(36) * std::size_t(size_) * std::size_t(size_) * 3; }
  /// The 36 views of `scan` / `viewpoint`, or nullptr when the set has none.
  const uint8_t* find(const std::string& scan, const std::string& viewpoint) const;
  /// Appends a viewpoint's 36 views (bytesPerViewpoint() bytes); InvalidArgument for a key
  /// already there or a wrong size.
  void add(const std::string& scan, const std::string& viewpoint, const std::vector<renderer::ImageRGB>& views);
  explicit ViewImageSet(int size = 0) : size_(size) {}

 private:
  int size_ = 0;
  std::unordered_map<std::string, std::size_t> index_;
  std::vector<uint8_t> bytes_;
};

/// Renders every viewpoint of the chosen scans (progress bar on stderr). Throws IoError for a
/// missing scans.txt, connectivity or mesh file (naming it), InvalidArgument for a bad size, no
/// scans or a scan listed twice.
ViewImageSet renderViewImages(const ViewImageOptions& options);

}  // namespace justask::features
