#pragma once
// The scans of a dataset folder made by `justask dataset generate` (or laid out the same way),
// with their graphs and meshes: shared by the feature precompute and the rendered views of
// end-to-end training. Not a public header.

#include <memory>
#include <string>
#include <vector>

#include "justask/navgraph/nav_graph.h"

namespace justask::features {

struct DatasetScan {
  std::string id, mesh;  ///< mesh: DIR/scans/<id>/<id>.glb
  std::shared_ptr<const navgraph::NavGraph> graph;
};

/// `scans`, or when empty DIR/connectivity/scans.txt. Errors start with `what` ("features"):
/// IoError for a missing scans.txt, InvalidArgument for no scans or a scan listed twice.
std::vector<std::string> datasetScanNames(const std::string& dataset, std::vector<std::string> scans,
                                          const std::string& what);
/// Each scan's connectivity (loaded) and mesh path; IoError naming a missing file.
std::vector<DatasetScan> loadDatasetScans(const std::string& dataset, const std::vector<std::string>& scans,
                                          const std::string& what);

}  // namespace justask::features
