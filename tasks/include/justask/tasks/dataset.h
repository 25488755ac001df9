#pragma once
// A whole procedural dataset in the layout Matterport3D / R2R users know:
//   <out>/scans/<scan>/<scan>.glb, .obj, .mtl, textures/, <scan>_semantic.json
//   <out>/connectivity/<scan>_connectivity.json, connectivity/scans.txt
//   <out>/tasks/R2R_{train,val_seen,val_unseen,test}.json (+ R2R_test_goals.json)
// Train and val_seen share houses; val_unseen and test use unseen houses. House i depends on
// the seed and i only. Resumable: a killed run continues with the houses it had not finished.

#include <cstdint>
#include <string>

namespace justask::tasks {

struct DatasetOptions {
  std::string out;              ///< output folder
  int trainHouses = 24;         ///< houses of train and val_seen
  int unseenHouses = 6;         ///< houses of val_unseen (first half) and test (second half)
  /// More houses of train and val_seen, numbered after the unseen ones, so that the unseen
  /// houses and every task of the first trainHouses + unseenHouses houses stay as they are
  /// without them (a larger training set for the same evaluation).
  int extraTrainHouses = 0;
  uint64_t seed = 1;
  int pathsPerHouse = 60;       ///< sampled paths per house (3 instructions each)
  double valSeenShare = 0.1;    ///< share of a training house's paths that go to val_seen
  int threads = 0;              ///< houses built in parallel; 0 = all cores
  bool progress = true;         ///< progress bar on stderr
};

/// Figures of a built dataset.
struct DatasetSummary {
  int houses = 0, twoFloorHouses = 0, rooms = 0, objects = 0;
  size_t triangles = 0;
  int viewpoints = 0;
  size_t edges = 0;
  double meanEdge = 0, meanDegree = 0;
  int components = 0;
  int paths[4] = {0, 0, 0, 0};         ///< train, val_seen, val_unseen, test
  int instructions[4] = {0, 0, 0, 0};
  int housesBuilt = 0;                 ///< by this run (the rest were already done)
  double seconds = 0;
};

/// Builds (or finishes) the dataset. Throws justask::Error on bad options or I/O failure.
DatasetSummary generateDataset(const DatasetOptions& options);
/// Human-readable summary.
std::string formatDatasetSummary(const DatasetSummary& s);
/// The scan id of house `index` of a dataset seed: 11 characters like Matterport's.
std::string datasetScanId(uint64_t seed, int index);

}  // namespace justask::tasks
