#include "justask/navgraph/nav_graph.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <queue>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"

namespace justask::navgraph {

using nlohmann::json;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string where(size_t i, const std::string& id) {
  std::string w = "viewpoint " + std::to_string(i);
  if (!id.empty()) w += " ('" + id + "')";
  return w;
}

std::string typeName(const json& v) { return v.type_name(); }

std::vector<uint8_t> readBoolArray(const json& vp, const char* key, size_t n, size_t i,
                                   const std::string& id, const std::string& source,
                                   bool required) {
  auto it = vp.find(key);
  if (it == vp.end()) {
    if (required) throw FormatError(source, where(i, id), std::string("missing key '") + key + "'");
    return std::vector<uint8_t>(n, 0);
  }
  if (!it->is_array()) {
    throw FormatError(source, where(i, id),
                      std::string("key '") + key + "': expected an array of " +
                          std::to_string(n) + " booleans, got " + typeName(*it));
  }
  if (it->size() != n) {
    throw FormatError(source, where(i, id),
                      std::string("key '") + key + "': expected " + std::to_string(n) +
                          " entries (one per viewpoint), got " + std::to_string(it->size()));
  }
  std::vector<uint8_t> out(n);
  for (size_t j = 0; j < n; ++j) {
    const json& b = (*it)[j];
    if (!b.is_boolean()) {
      throw FormatError(source, where(i, id),
                        std::string("key '") + key + "' entry " + std::to_string(j) +
                            ": expected a boolean, got " + typeName(b));
    }
    out[j] = b.get<bool>() ? 1 : 0;
  }
  return out;
}

}  // namespace

/// All-pairs shortest paths of one scan (Dijkstra from every included viewpoint).
class Geodesics {
 public:
  explicit Geodesics(const NavGraph& g) : n_(size_t(g.size())) {
    dist_.assign(n_ * n_, kInf);
    parent_.assign(n_ * n_, -1);
    using Item = std::pair<double, int>;
    std::vector<char> done(n_);
    for (size_t root = 0; root < n_; ++root) {
      if (!g.viewpoint(int(root)).included) continue;
      double* d = &dist_[root * n_];
      int* parent = &parent_[root * n_];
      std::fill(done.begin(), done.end(), 0);
      std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
      d[root] = 0;
      parent[root] = int(root);
      heap.push({0.0, int(root)});
      while (!heap.empty()) {
        auto [du, u] = heap.top();
        heap.pop();
        if (done[size_t(u)]) continue;
        done[size_t(u)] = 1;
        for (const Neighbor& nb : g.neighbors(u)) {
          const double nd = du + nb.weight;
          if (nd < d[nb.index]) {
            d[nb.index] = nd;
            parent[nb.index] = u;
            heap.push({nd, nb.index});
          }
        }
      }
    }
  }
  double distance(int i, int j) const { return dist_[size_t(i) * n_ + size_t(j)]; }
  // Parent of v on the shortest-path tree rooted at root = next hop from v towards root.
  int parent(int root, int v) const { return parent_[size_t(root) * n_ + size_t(v)]; }

 private:
  size_t n_;
  std::vector<double> dist_;
  std::vector<int> parent_;
};

NavGraph::~NavGraph() = default;

std::shared_ptr<const NavGraph> NavGraph::parse(const std::string& scan, const std::string& text,
                                                const std::string& source) {
  const json root = parseJson(text, source);
  if (!root.is_array()) {
    throw FormatError(source, "top level", "expected an array of viewpoints, got " + typeName(root));
  }
  if (root.empty()) throw FormatError(source, "top level", "no viewpoints");
  const size_t n = root.size();
  std::vector<Viewpoint> vps(n);
  std::vector<uint8_t> unobstructed(n * n), visible(n * n);
  for (size_t i = 0; i < n; ++i) {
    const json& vp = root[i];
    if (!vp.is_object()) {
      throw FormatError(source, where(i, ""), "expected an object, got " + typeName(vp));
    }
    Viewpoint& v = vps[i];
    v.index = int(i);
    auto id = vp.find("image_id");
    if (id == vp.end()) throw FormatError(source, where(i, ""), "missing key 'image_id'");
    if (!id->is_string()) {
      throw FormatError(source, where(i, ""), "key 'image_id': expected a string, got " + typeName(*id));
    }
    v.id = id->get<std::string>();
    if (v.id.empty()) throw FormatError(source, where(i, ""), "key 'image_id': empty string");

    auto pose = vp.find("pose");
    if (pose == vp.end()) throw FormatError(source, where(i, v.id), "missing key 'pose'");
    if (!pose->is_array()) {
      throw FormatError(source, where(i, v.id),
                        "key 'pose': expected an array of 16 numbers, got " + typeName(*pose));
    }
    if (pose->size() != 16) {
      throw FormatError(source, where(i, v.id),
                        "key 'pose': expected 16 numbers (row-major 4x4), got " +
                            std::to_string(pose->size()));
    }
    for (size_t k = 0; k < 16; ++k) {
      const json& x = (*pose)[k];
      if (!x.is_number()) {
        throw FormatError(source, where(i, v.id),
                          "key 'pose' entry " + std::to_string(k) + ": expected a number, got " +
                              typeName(x));
      }
      double& entry = v.pose(long(k / 4), long(k % 4));
      entry = x.get<double>();
      if (!std::isfinite(entry)) {
        throw FormatError(source, where(i, v.id),
                          "key 'pose' entry " + std::to_string(k) + ": not finite");
      }
    }
    v.position = v.pose.topRightCorner<3, 1>();

    auto inc = vp.find("included");
    if (inc == vp.end()) throw FormatError(source, where(i, v.id), "missing key 'included'");
    if (!inc->is_boolean()) {
      throw FormatError(source, where(i, v.id), "key 'included': expected a boolean, got " + typeName(*inc));
    }
    v.included = inc->get<bool>();

    auto h = vp.find("height");
    if (h != vp.end()) {
      if (!h->is_number()) {
        throw FormatError(source, where(i, v.id), "key 'height': expected a number, got " + typeName(*h));
      }
      v.height = h->get<double>();
      if (!std::isfinite(v.height)) throw FormatError(source, where(i, v.id), "key 'height': not finite");
      v.hasHeight = true;
    }
    auto u = readBoolArray(vp, "unobstructed", n, i, v.id, source, true);
    std::copy(u.begin(), u.end(), unobstructed.begin() + std::ptrdiff_t(i * n));
    auto vis = readBoolArray(vp, "visible", n, i, v.id, source, false);
    std::copy(vis.begin(), vis.end(), visible.begin() + std::ptrdiff_t(i * n));
  }
  // Duplicate ids.
  std::unordered_map<std::string_view, size_t> seen;
  for (size_t i = 0; i < n; ++i) {
    auto [it, fresh] = seen.emplace(vps[i].id, i);
    if (!fresh) {
      throw FormatError(source, where(i, vps[i].id),
                        "duplicate image_id (also viewpoint " + std::to_string(it->second) + ")");
    }
  }
  return fromData(scan, std::move(vps), std::move(unobstructed), std::move(visible));
}

std::shared_ptr<const NavGraph> NavGraph::loadFile(const std::string& path, const std::string& scan) {
  std::string scanId = scan;
  if (scanId.empty()) {
    scanId = std::filesystem::path(path).filename().string();
    const std::string suffix = "_connectivity.json";
    if (scanId.size() > suffix.size() &&
        scanId.compare(scanId.size() - suffix.size(), suffix.size(), suffix) == 0) {
      scanId.resize(scanId.size() - suffix.size());
    } else if (auto dot = scanId.rfind('.'); dot != std::string::npos) {
      scanId.resize(dot);
    }
  }
  return parse(scanId, readFile(path), path);
}

std::shared_ptr<const NavGraph> NavGraph::fromData(const std::string& scan,
                                                   std::vector<Viewpoint> viewpoints,
                                                   std::vector<uint8_t> unobstructed,
                                                   std::vector<uint8_t> visible) {
  const size_t n = viewpoints.size();
  if (unobstructed.size() != n * n) {
    throw InvalidArgument("NavGraph '" + scan + "': unobstructed matrix has " +
                          std::to_string(unobstructed.size()) + " entries, expected " +
                          std::to_string(n * n));
  }
  if (visible.empty()) visible.assign(n * n, 0);
  if (visible.size() != n * n) {
    throw InvalidArgument("NavGraph '" + scan + "': visible matrix has " +
                          std::to_string(visible.size()) + " entries, expected " +
                          std::to_string(n * n));
  }
  std::shared_ptr<NavGraph> g(new NavGraph());
  g->scan_ = scan;
  g->viewpoints_ = std::move(viewpoints);
  for (size_t i = 0; i < n; ++i) g->viewpoints_[i].index = int(i);
  g->unobstructed_ = std::move(unobstructed);
  g->visible_ = std::move(visible);
  g->finalize();
  return g;
}

void NavGraph::finalize() {
  const size_t n = viewpoints_.size();
  byId_.clear();
  byId_.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3& p = viewpoints_[i].position;
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
      throw InvalidArgument("NavGraph '" + scan_ + "': viewpoint " + std::to_string(i) + " ('" +
                            viewpoints_[i].id + "') has a non-finite position");
    }
    if (!byId_.emplace(viewpoints_[i].id, int(i)).second) {
      throw InvalidArgument("NavGraph '" + scan_ + "': duplicate viewpoint id '" +
                            viewpoints_[i].id + "'");
    }
  }
  numIncluded_ = int(std::count_if(viewpoints_.begin(), viewpoints_.end(),
                                   [](const Viewpoint& v) { return v.included; }));

  // Directed navigable transitions, with MatterSim's single-precision geometry: positions
  // are floats, offsets and lengths are float vector operations.
  navOffsets_.assign(n + 1, 0);
  navEdges_.clear();
  for (size_t i = 0; i < n; ++i) {
    navOffsets_[i] = navEdges_.size();
    const Vec3& p = viewpoints_[i].position;
    for (size_t j = 0; j < n; ++j) {
      if (j == i || !unobstructed_[i * n + j] || !viewpoints_[j].included) continue;
      const Vec3& q = viewpoints_[j].position;
      const float tx = float(q.x()) - float(p.x());
      const float ty = float(q.y()) - float(p.y());
      const float tz = float(q.z()) - float(p.z());
      NavEdge e;
      e.target = int(j);
      e.distance = double(std::sqrt((tx * tx + ty * ty) + tz * tz));
      const float hlen = std::sqrt(tx * tx + ty * ty);
      e.elevation = std::atan2(double(tz), double(hlen));
      const float inv = 1.0f / hlen;
      e.dx = tx;
      e.dy = ty;
      e.ux = tx * inv;
      e.uy = ty * inv;
      navEdges_.push_back(e);
    }
  }
  navOffsets_[n] = navEdges_.size();

  // Undirected graph between included viewpoints (an edge when either direction is
  // unobstructed), weights in double precision as the R2R evaluation computes them.
  edges_.clear();
  std::vector<std::vector<Neighbor>> adj(n);
  for (size_t i = 0; i < n; ++i) {
    if (!viewpoints_[i].included) continue;
    for (size_t j = i + 1; j < n; ++j) {
      if (!viewpoints_[j].included) continue;
      if (!unobstructed_[i * n + j] && !unobstructed_[j * n + i]) continue;
      const Vec3& a = viewpoints_[i].position;
      const Vec3& b = viewpoints_[j].position;
      const double w = std::sqrt((a.x() - b.x()) * (a.x() - b.x()) + (a.y() - b.y()) * (a.y() - b.y()) +
                                 (a.z() - b.z()) * (a.z() - b.z()));
      edges_.push_back({int(i), int(j), w});
      adj[i].push_back({int(j), w});
      adj[j].push_back({int(i), w});
    }
  }
  neighborOffsets_.assign(n + 1, 0);
  neighborList_.clear();
  for (size_t i = 0; i < n; ++i) {
    neighborOffsets_[i] = neighborList_.size();
    neighborList_.insert(neighborList_.end(), adj[i].begin(), adj[i].end());
  }
  neighborOffsets_[n] = neighborList_.size();
}

int NavGraph::find(std::string_view id) const {
  auto it = byId_.find(id);
  return it == byId_.end() ? -1 : it->second;
}

int NavGraph::index(std::string_view id) const {
  const int i = find(id);
  if (i < 0) throw NotFound("unknown viewpoint '" + std::string(id) + "' in scan '" + scan_ + "'");
  return i;
}

Span<NavEdge> NavGraph::navigable(int i) const {
  const size_t b = navOffsets_[size_t(i)], e = navOffsets_[size_t(i) + 1];
  return Span<NavEdge>(navEdges_.data() + b, e - b);
}

Span<Neighbor> NavGraph::neighbors(int i) const {
  const size_t b = neighborOffsets_[size_t(i)], e = neighborOffsets_[size_t(i) + 1];
  return Span<Neighbor>(neighborList_.data() + b, e - b);
}

bool NavGraph::adjacent(int i, int j) const {
  for (const Neighbor& nb : neighbors(i)) {
    if (nb.index == j) return true;
  }
  return false;
}

const Geodesics& NavGraph::geodesics() const {
  std::call_once(geodesicsOnce_, [this] { geodesics_ = std::make_unique<Geodesics>(*this); });
  return *geodesics_;
}

double NavGraph::distance(int i, int j) const { return geodesics().distance(i, j); }

int NavGraph::nextHop(int from, int to) const {
  if (from == to) return from;
  return geodesics().parent(to, from);
}

std::vector<int> NavGraph::shortestPath(int i, int j) const {
  std::vector<int> path;
  if (nextHop(i, j) < 0) return path;
  path.push_back(i);
  while (path.back() != j) path.push_back(nextHop(path.back(), j));
  return path;
}

std::string NavGraph::toJson() const {
  // Written by hand (not via a DOM) to keep the published layout: one object per
  // viewpoint, keys in the original order, compact arrays.
  const size_t n = viewpoints_.size();
  std::string out;
  out.reserve(n * (n * 12 + 400));
  out += "[";
  char buf[64];
  for (size_t i = 0; i < n; ++i) {
    const Viewpoint& v = viewpoints_[i];
    if (i) out += ",";
    out += "{\"image_id\":" + json(v.id).dump() + ",\"pose\":[";
    for (size_t k = 0; k < 16; ++k) {
      if (k) out += ",";
      out += json(v.pose(long(k / 4), long(k % 4))).dump();
    }
    out += std::string("],\"included\":") + (v.included ? "true" : "false");
    out += ",\"visible\":[";
    for (size_t j = 0; j < n; ++j) {
      if (j) out += ",";
      out += visible_[i * n + j] ? "true" : "false";
    }
    out += "],\"unobstructed\":[";
    for (size_t j = 0; j < n; ++j) {
      if (j) out += ",";
      out += unobstructed_[i * n + j] ? "true" : "false";
    }
    out += "]";
    if (v.hasHeight) {
      std::snprintf(buf, sizeof buf, "%s", json(v.height).dump().c_str());
      out += std::string(",\"height\":") + buf;
    }
    out += "}";
  }
  out += "]";
  return out;
}

// ---------------------------------------------------------------------------------------

std::vector<std::string> readScanList(const std::string& path) {
  std::istringstream in(readFile(path));
  std::vector<std::string> scans;
  std::string line;
  while (std::getline(in, line)) {
    auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos || line[b] == '#') continue;
    auto e = line.find_last_not_of(" \t\r");
    scans.push_back(line.substr(b, e - b + 1));
  }
  if (scans.empty()) throw FormatError(path, "", "no scan ids");
  return scans;
}

NavGraphSet NavGraphSet::load(const std::string& path, const std::vector<std::string>& scans,
                              int threads) {
  namespace fs = std::filesystem;
  NavGraphSet set;
  set.source_ = path;
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) {
    set.add(NavGraph::loadFile(path));
    return set;
  }
  if (!fs::is_directory(path, ec)) {
    throw IoError(path + ": no such connectivity folder or file");
  }
  std::vector<std::string> ids = scans;
  if (ids.empty()) {
    const std::string list = joinPath(path, "scans.txt");
    if (!fs::exists(list, ec)) {
      throw IoError(list + ": missing (a connectivity folder lists its scans in scans.txt)");
    }
    ids = readScanList(list);
  }
  std::vector<std::shared_ptr<const NavGraph>> graphs(ids.size());
  std::vector<std::exception_ptr> errors(ids.size());
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t k; (k = next.fetch_add(1)) < ids.size();) {
      try {
        graphs[k] = NavGraph::loadFile(joinPath(path, ids[k] + "_connectivity.json"), ids[k]);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
  };
  int nthreads = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  nthreads = std::min<int>(nthreads, int(ids.size()));
  std::vector<std::thread> pool;
  for (int t = 1; t < nthreads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  for (auto& g : graphs) set.add(std::move(g));
  return set;
}

void NavGraphSet::add(std::shared_ptr<const NavGraph> graph) {
  if (!byScan_.emplace(graph->scan(), int(graphs_.size())).second) {
    throw InvalidArgument("scan '" + graph->scan() + "' loaded twice");
  }
  graphs_.push_back(std::move(graph));
}

int NavGraphSet::find(const std::string& scan) const {
  auto it = byScan_.find(scan);
  return it == byScan_.end() ? -1 : it->second;
}

int NavGraphSet::index(const std::string& scan) const {
  const int i = find(scan);
  if (i < 0) {
    throw NotFound("unknown scan '" + scan + "' (not among the " + std::to_string(size()) +
                   " graphs loaded from " + (source_.empty() ? "memory" : source_) + ")");
  }
  return i;
}

const NavGraph& NavGraphSet::get(const std::string& scan) const { return at(index(scan)); }

}  // namespace justask::navgraph
