#pragma once
// Feature precompute over a dataset: renders the 36 discretized views of every viewpoint and
// runs a CNN (OpenCV DNN) on them, writing an R2R TSV or HDF5 feature store.
//
// Rendering and the CNN overlap: a renderer thread fills a bounded queue of viewpoints, the
// calling thread runs the CNN. Crash safety: every finished viewpoint is appended to a work
// log `<out>.worklog` (length-prefixed records with a checksum, fsync'd); a killed run (kill -9
// included) leaves at most one torn record, which the next run drops. When every viewpoint is
// done the log is compacted into the store (written atomically) and removed. The store holds
// rows in key order, so an interrupted-and-resumed run gives the same bytes as one straight run.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "justask/features/extractor.h"
#include "justask/features/feature_store.h"
#include "justask/renderer/renderer.h"

namespace justask::features {

/// The default CNN shipped with the project (assets/models/default_cnn.onnx): looked up in
/// $JUSTASK_ASSETS/models, next to the executable (../assets, ../../assets) and in the source
/// tree this binary was built from. Throws IoError listing the places tried.
std::string defaultCnnPath();

/// Extractor options for a model file: preprocessing and output layer from its sidecar
/// `<model without extension>.json` ({"preprocess": {"resize", "crop", "bgr", "mean", "std",
/// "scale"}, "output": name}) when there is one, else ExtractorOptions' defaults
/// (torchvision-style). Throws FormatError for a malformed sidecar.
ExtractorOptions modelExtractorOptions(const std::string& model);

/// The scans of split `split` ("train", "val_seen", "val_unseen", "test") of a dataset made by
/// `justask dataset generate`: the distinct `scan` fields of DIR/tasks/R2R_<split>.json, in
/// order of first appearance. Throws IoError / FormatError naming the file.
std::vector<std::string> datasetSplitScans(const std::string& dataset, const std::string& split);
/// The scans of several splits, each once, in order of first appearance.
std::vector<std::string> datasetSplitScans(const std::string& dataset, const std::vector<std::string>& splits);

struct PrecomputeOptions {
  std::string dataset;              ///< DIR/scans/<scan>/<scan>.glb and DIR/connectivity/
  std::string model;                ///< ONNX (or Caffe prototxt) file; "" = defaultCnnPath()
  std::string weights;              ///< Caffe weights, when the model needs them
  std::string out;                  ///< store: .tsv, .h5 or .hdf5
  std::vector<std::string> scans;   ///< empty = DIR/connectivity/scans.txt
  int width = 640, height = 480;    ///< rendered view size, pixels (R2R: 640 x 480)
  double vfovDeg = 60;              ///< vertical field of view, degrees
  std::optional<Preprocess> pre;    ///< unset = the model's sidecar JSON, else the defaults
  std::string outputLayer;          ///< unset ("") = the sidecar's, else the net's default
  int batch = 36;                   ///< images per CNN forward pass
  int threads = 0;                  ///< OpenCV threads, 0 = all cores
  int renderThreads = 0;            ///< Embree threads, 0 = all cores
  renderer::Backend backend = renderer::Backend::Auto;
  Precision precision = Precision::Float32;  ///< HDF5 only
  int queueDepth = 4;               ///< rendered viewpoints waiting for the CNN, at most
  bool progress = true;             ///< progress bar with ETA on stderr
  /// A finished store (or a work log) made with another model or other settings, or a store
  /// without its fingerprint file, is computed again and replaced instead of refused.
  bool replaceStale = false;
  /// For tests: stop after this many newly computed viewpoints, as if killed (the work log
  /// stays, no store is written). 0 = run to the end.
  std::size_t stopAfter = 0;
};

struct PrecomputeResult {
  std::size_t viewpoints = 0;   ///< in the chosen scans
  std::size_t computed = 0;     ///< by this run (this rank)
  std::size_t computedByAll = 0;  ///< by every rank of the job (rank 0; = computed for one process)
  int ranks = 1;                ///< processes that shared the job (mpirun)
  std::size_t resumed = 0;      ///< found finished in the work log
  std::size_t droppedBytes = 0; ///< of a torn last record dropped from the work log
  int dim = 0;                  ///< feature dimension D
  double seconds = 0;           ///< wall time of this run
  double renderSeconds = 0;     ///< time the renderer thread spent rendering
  double cnnSeconds = 0;        ///< time spent in the CNN
  bool complete = false;        ///< the store was written (false after stopAfter)
  bool alreadyDone = false;     ///< the store was there, made with this model and settings: nothing done
  std::string model;            ///< the model file used
  std::string rendererDescription;
};

/// `<out>.worklog`.
std::string workLogPath(const std::string& out);
/// The work log of rank `rank` of a sharded run (mpirun): rank 0's is workLogPath(out), rank
/// r's `<out>.worklog.<r>`.
std::string rankWorkLogPath(const std::string& out, int rank);
/// The work logs there are for `out` (any run's rank count), rank 0's first.
std::vector<std::string> existingWorkLogs(const std::string& out);
/// `<out>.fingerprint`: written beside a finished store, the model's digest and every setting
/// that shapes the features; a rerun reuses the store only when they are the same.
std::string fingerprintPath(const std::string& out);

/// Runs (or resumes) a precompute. Throws IoError (missing dataset, mesh or model),
/// FormatError (a model OpenCV cannot read; a work log of another file format),
/// InvalidArgument (bad options; a work log, or a finished store, written with other settings
/// or another model, or a store without its fingerprint file: the message says to remove it;
/// see `replaceStale`).
PrecomputeResult precomputeFeatures(const PrecomputeOptions& options);

}  // namespace justask::features
