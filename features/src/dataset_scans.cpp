#include "dataset_scans.h"

#include <filesystem>
#include <set>

#include "justask/core/error.h"
#include "justask/core/file_util.h"

namespace justask::features {

namespace fs = std::filesystem;

std::vector<std::string> datasetScanNames(const std::string& dataset, std::vector<std::string> scans,
                                          const std::string& what) {
  std::error_code ec;
  if (scans.empty()) {
    const std::string list = joinPath(joinPath(dataset, "connectivity"), "scans.txt");
    if (!fs::is_regular_file(list, ec))
      throw IoError(what + ": " + list + " not found (is '" + dataset + "' a dataset folder?)");
    scans = navgraph::readScanList(list);
  }
  if (scans.empty()) throw InvalidArgument(what + ": " + dataset + ": no scans");
  const std::set<std::string> uniq(scans.begin(), scans.end());
  if (uniq.size() != scans.size()) throw InvalidArgument(what + ": a scan is listed twice");
  return scans;
}

std::vector<DatasetScan> loadDatasetScans(const std::string& dataset, const std::vector<std::string>& scans,
                                          const std::string& what) {
  std::error_code ec;
  std::vector<DatasetScan> out;
  for (const auto& s : scans) {
    DatasetScan sc;
    sc.id = s;
    const std::string conn = joinPath(joinPath(dataset, "connectivity"), s + "_connectivity.json");
    if (!fs::is_regular_file(conn, ec)) throw IoError(what + ": " + conn + ": connectivity of scan '" + s + "' not found");
    sc.graph = navgraph::NavGraph::loadFile(conn, s);
    sc.mesh = joinPath(joinPath(joinPath(dataset, "scans"), s), s + ".glb");
    if (!fs::is_regular_file(sc.mesh, ec)) throw IoError(what + ": " + sc.mesh + ": mesh of scan '" + s + "' not found");
    out.push_back(std::move(sc));
  }
  return out;
}

}  // namespace justask::features
