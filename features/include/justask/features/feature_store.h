#pragma once
// Precomputed image feature stores (docs/CONVENTIONS.md, "Precomputed image features"):
// an in-memory map "<scan>_<viewpoint>" -> [36, D] float32, the R2R TSV layout
// (ResNet-152-imagenet.tsv) and HDF5 with one dataset per key (HAMT, DUET).

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace justask::features {

/// Number of discretized views per viewpoint (12 headings x 3 elevations).
inline constexpr int kViewsPerViewpoint = 36;

/// The features of one viewpoint: 36 x D float32 in viewIndex order, held in `data` or, read
/// from an HDF5 store, in memory its store keeps alive for all its entries (`shared`, `data`
/// empty): where they lie in the memory-mapped file (`inFile`: float32) or in one buffer of
/// the converted values (float16).
struct ViewpointFeatures {
  std::string scan, viewpoint;
  int imageW = 640, imageH = 480;
  double vfov = 60;
  std::vector<float> data;  // 36 x D, viewIndex order
  const float* shared = nullptr;  ///< 36 x D outside `data`
  std::size_t sharedCount = 0;    ///< values at `shared`
  bool inFile = false;            ///< `shared` lies in a memory-mapped store file
  const float* values() const { return shared ? shared : data.data(); }
  std::size_t size() const { return shared ? sharedCount : data.size(); }
};

/// Precision of the values in an HDF5 store.
enum class Precision { Float32, Float16 };

/// A whole feature store in memory, keyed "<scan>_<viewpoint>".
class FeatureStore {
 public:
  /// "<scan>_<viewpoint>".
  static std::string key(const std::string& scan, const std::string& viewpoint);

  /// D, the feature size of one view; 0 while the store is empty.
  int dim() const { return dim_; }
  std::size_t size() const { return entries_.size(); }
  bool empty() const { return entries_.empty(); }
  bool contains(const std::string& scan, const std::string& viewpoint) const;

  /// The 36 x D values of a viewpoint. Throws NotFound (an InvalidArgument) naming the key.
  const float* get(const std::string& scan, const std::string& viewpoint) const;
  /// The whole record (image size, vfov...). Throws NotFound naming the key.
  const ViewpointFeatures& entry(const std::string& scan, const std::string& viewpoint) const;

  /// Adds or replaces a viewpoint. It must hold 36 x D values, D shared by all entries
  /// (the first put fixes D); otherwise InvalidArgument naming the key and the sizes. Shared
  /// values must lie in memory that keepAlive() holds.
  void put(ViewpointFeatures features);
  /// Holds `owner` (a mapped file, a buffer) as long as this store or a copy of it lives.
  void keepAlive(std::shared_ptr<const void> owner) { owners_.push_back(std::move(owner)); }
  /// Values memory-mapped from a file (paged in by the OS as they are read) rather than held.
  std::size_t mappedEntries() const { return mappedEntries_; }

  /// All keys, sorted.
  std::vector<std::string> keys() const;
  /// The records in key order.
  const std::map<std::string, ViewpointFeatures>& entries() const { return entries_; }

 private:
  std::map<std::string, ViewpointFeatures> entries_;
  int dim_ = 0;
  std::size_t mappedEntries_ = 0;
  std::vector<std::shared_ptr<const void>> owners_;
};

/// Reads an R2R TSV (no header; scanId, viewpointId, image_w, image_h, vfov, features as
/// base64 of little-endian float32). Lines may end in "\n" or "\r\n". D comes from the first
/// row; a bad row throws FormatError naming the file, the line and the problem.
FeatureStore readTsv(const std::string& path);
/// Writes the R2R TSV layout, rows in key order ending in "\r\n" (as Python's csv module),
/// atomically (temporary file + rename).
void writeTsv(const FeatureStore& store, const std::string& path);

/// Reads an HDF5 store: every dataset in the root group is a key with shape [36, D]
/// (float32 or float16). Another rank or shape throws FormatError naming the dataset.
/// Contiguous, unfiltered float32 datasets (as writeHdf5 writes them) are not read but
/// memory-mapped: the store is ready once its structure is read, and the OS pages the values
/// in (and out) as they are used. Contiguous IEEE float16 is converted into one buffer for all
/// entries; other layouts and types are read through HDF5.
FeatureStore readHdf5(const std::string& path);
/// Writes one dataset per key, shape [36, D], atomically (temporary file + rename).
/// The scan, viewpoint, image_w, image_h and vfov are kept as attributes of each dataset.
void writeHdf5(const FeatureStore& store, const std::string& path,
               Precision precision = Precision::Float32);

/// By extension: .tsv, .h5 or .hdf5. Anything else throws InvalidArgument.
FeatureStore loadFeatureStore(const std::string& path);
/// By extension: .tsv (precision ignored, always float32), .h5 or .hdf5.
void saveFeatureStore(const FeatureStore& store, const std::string& path,
                      Precision precision = Precision::Float32);

}  // namespace justask::features
