// Navigation graph builder: walkability grid -> regions -> farthest-point sampling with
// geodesic Lloyd relaxation -> clearance sweeps -> repair -> pruning -> line of sight.

#include "justask/navgraph/graph_builder.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <queue>
#include <set>
#include <thread>
#include <unordered_set>

#include "justask/core/error.h"
#include "justask/core/progress.h"
#include "justask/core/timer.h"

namespace justask::navgraph {

using scene::RayCaster;
using scene::Vec3f;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kStackMerge = 0.1f;  // standable surfaces closer than this in one column: keep the top, m
constexpr size_t kMaxColumns = size_t(40) * 1000 * 1000;

// ---------------------------------------------------------------------------------------
// Helpers

uint64_t mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

uint64_t fnv1a(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

double dist3(const Vec3f& a, const Vec3f& b) {
  const double dx = double(a.x()) - b.x(), dy = double(a.y()) - b.y(), dz = double(a.z()) - b.z();
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

double round4(double v) { return std::round(v * 1e4) / 1e4; }

// Runs f(i) for i in [0, n) on `threads` workers (0 = all cores); rethrows the first error.
void parallelFor(size_t n, int threads, const std::function<void(size_t)>& f) {
  size_t workers = threads > 0 ? size_t(threads) : size_t(std::max(1u, std::thread::hardware_concurrency()));
  workers = std::min(workers, std::max<size_t>(1, n / 8));
  if (workers <= 1) {
    for (size_t i = 0; i < n; ++i) f(i);
    return;
  }
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex errorMutex;
  auto work = [&] {
    try {
      for (;;) {
        const size_t begin = next.fetch_add(8);
        if (begin >= n) break;
        for (size_t i = begin; i < std::min(n, begin + 8); ++i) f(i);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(errorMutex);
      if (!error) error = std::current_exception();
      next = n;
    }
  };
  std::vector<std::thread> pool;
  for (size_t t = 0; t + 1 < workers; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// Union-find over ints.
struct Dsu {
  std::vector<int> parent;
  explicit Dsu(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[size_t(x)] != x) x = parent[size_t(x)] = parent[size_t(parent[size_t(x)])];
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[size_t(std::max(a, b))] = std::min(a, b);
  }
};

// ---------------------------------------------------------------------------------------
// Walkability grid

struct WalkNode {
  Vec3f floor = Vec3f::Zero();  // cell centre on the surface, metres
  bool roofed = false;  // something overhead within maxCeiling
  int region = -1;
};

struct WalkGraph {
  std::vector<WalkNode> nodes;
  std::vector<size_t> offsets;  // CSR
  std::vector<int> targets;
  std::vector<double> weights;
};

struct BuildContext {
  const RayCaster& rays;
  const scene::Robot& robot;
  const GraphBuildOptions& o;
  float radius, body, step;

  bool sweep(const Vec3f& a, const Vec3f& b) const { return rays.clearSweep(a, b, radius, body, step); }
};

WalkGraph buildWalkGraph(const BuildContext& c) {
  const scene::Scene& s = c.rays.scene();
  scene::Bounds b = s.bounds;
  if (b.empty()) {
    for (const auto& p : s.positions) b.extend(p);
  }
  WalkGraph g;
  if (b.empty()) return g;
  const double cell = c.o.cell;
  const int nx = std::max(1, int(std::ceil((double(b.max.x()) - b.min.x()) / cell)));
  const int ny = std::max(1, int(std::ceil((double(b.max.y()) - b.min.y()) / cell)));
  if (size_t(nx) * size_t(ny) > kMaxColumns) {
    throw InvalidArgument("navgraph build: scene '" + s.name + "' is too large for a " + std::to_string(cell) +
                          " m grid (" + std::to_string(nx) + " x " + std::to_string(ny) + " cells)");
  }
  const float topZ = b.max.z() + 1.0f;
  const size_t columns = size_t(nx) * size_t(ny);
  std::vector<std::vector<WalkNode>> perColumn(columns);
  ProgressBar bar("walkable cells", columns, c.o.progress);
  std::atomic<size_t> done{0};
  std::mutex barMutex;
  parallelFor(columns, c.o.threads, [&](size_t col) {
    const int i = int(col % size_t(nx)), j = int(col / size_t(nx));
    const float x = float(double(b.min.x()) + (i + 0.5) * cell);
    const float y = float(double(b.min.y()) + (j + 0.5) * cell);
    std::vector<WalkNode>& out = perColumn[col];
    for (const scene::RayHit& h : c.rays.surfacesBelow(x, y, topZ, 0.7f)) {
      if (c.o.orientedFloors && !h.frontFace) continue;
      const float z = h.point.z();
      if (!out.empty() && out.back().floor.z() - z < kStackMerge) continue;
      const Vec3f f{x, y, z};
      if (!c.rays.standable(f, c.radius, c.body, c.step)) continue;
      WalkNode n;
      n.floor = f;
      n.roofed = c.rays.occludedRay({x, y, z + 0.05f}, {0, 0, 1}, 0.0f, float(c.o.maxCeiling));
      out.push_back(n);
    }
    if (c.o.progress && (++done % 256 == 0)) {
      std::lock_guard<std::mutex> lock(barMutex);
      bar.update(done);
    }
  });
  if (c.o.progress) {
    bar.update(columns);
    bar.finish();
  }

  // Flatten in column order; remember each column's node range.
  std::vector<size_t> colStart(columns + 1, 0);
  for (size_t k = 0; k < columns; ++k) {
    colStart[k] = g.nodes.size();
    g.nodes.insert(g.nodes.end(), perColumn[k].begin(), perColumn[k].end());
  }
  colStart[columns] = g.nodes.size();
  // 8-neighbour adjacency within one step height; a diagonal step needs both cells beside it
  // walkable at a similar height (no corner cutting past furniture corners).
  auto nodeNear = [&](int ii, int jj, float z) {
    if (ii < 0 || jj < 0 || ii >= nx || jj >= ny) return false;
    const size_t kk = size_t(jj) * size_t(nx) + size_t(ii);
    for (size_t q = colStart[kk]; q < colStart[kk + 1]; ++q) {
      if (std::abs(g.nodes[q].floor.z() - z) <= c.step) return true;
    }
    return false;
  };
  g.offsets.assign(g.nodes.size() + 1, 0);
  for (size_t k = 0; k < columns; ++k) {
    const int i = int(k % size_t(nx)), j = int(k / size_t(nx));
    for (size_t a = colStart[k]; a < colStart[k + 1]; ++a) {
      g.offsets[a] = g.targets.size();
      const float za = g.nodes[a].floor.z();
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          if (di == 0 && dj == 0) continue;
          const int ii = i + di, jj = j + dj;
          if (ii < 0 || jj < 0 || ii >= nx || jj >= ny) continue;
          if (di != 0 && dj != 0 && (!nodeNear(i + di, j, za) || !nodeNear(i, j + dj, za))) continue;
          const size_t kk = size_t(jj) * size_t(nx) + size_t(ii);
          for (size_t q = colStart[kk]; q < colStart[kk + 1]; ++q) {
            if (std::abs(g.nodes[q].floor.z() - za) > c.step) continue;
            g.targets.push_back(int(q));
            g.weights.push_back(dist3(g.nodes[a].floor, g.nodes[q].floor));
          }
        }
      }
    }
  }
  g.offsets[g.nodes.size()] = g.targets.size();
  return g;
}

// Multi-source Dijkstra that only lowers `dist`; `owner` takes the source label and `pred`
// (optional) the predecessor node.
void relax(const WalkGraph& g, std::vector<double>& dist, std::vector<int>& owner,
           const std::vector<std::pair<int, int>>& sources, std::vector<int>* pred = nullptr) {
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (const auto& [node, label] : sources) {
    if (dist[size_t(node)] > 0 || owner[size_t(node)] < 0) {
      dist[size_t(node)] = 0;
      owner[size_t(node)] = label;
      if (pred) (*pred)[size_t(node)] = -1;
      queue.push({0.0, node});
    }
  }
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > dist[size_t(u)]) continue;
    for (size_t e = g.offsets[size_t(u)]; e < g.offsets[size_t(u) + 1]; ++e) {
      const int v = g.targets[e];
      const double nd = d + g.weights[e];
      if (nd < dist[size_t(v)]) {
        dist[size_t(v)] = nd;
        owner[size_t(v)] = owner[size_t(u)];
        if (pred) (*pred)[size_t(v)] = u;
        queue.push({nd, v});
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// Viewpoint graph under construction

struct Draft {
  std::vector<int> node;    // per viewpoint: walk node
  std::vector<int> region;  // per viewpoint
  std::vector<std::set<int>> adj;  // candidate edges (clear sweeps)
};

Vec3f cameraOf(const WalkGraph& g, const Draft& d, int v, double cameraHeight) {
  Vec3f p = g.nodes[size_t(d.node[size_t(v)])].floor;
  p.z() = float(double(p.z()) + cameraHeight);
  return p;
}

// Tests sweeps from viewpoint v to every earlier-or-later viewpoint of its region within maxEdge.
void connectNew(const BuildContext& c, const WalkGraph& g, Draft& d, int v) {
  const Vec3f fv = g.nodes[size_t(d.node[size_t(v)])].floor;
  for (int u = 0; u < int(d.node.size()); ++u) {
    if (u == v || d.region[size_t(u)] != d.region[size_t(v)]) continue;
    const Vec3f fu = g.nodes[size_t(d.node[size_t(u)])].floor;
    if (dist3(fu, fv) > c.o.maxEdge) continue;
    if (c.sweep(fu, fv)) {
      d.adj[size_t(u)].insert(v);
      d.adj[size_t(v)].insert(u);
    }
  }
}

std::vector<int> componentsOf(const Draft& d) {
  const int n = int(d.node.size());
  Dsu dsu(static_cast<size_t>(n));
  for (int a = 0; a < n; ++a) {
    for (int b : d.adj[size_t(a)]) dsu.unite(a, b);
  }
  std::vector<int> comp(static_cast<size_t>(n));
  for (int a = 0; a < n; ++a) comp[size_t(a)] = dsu.find(a);
  return comp;
}

// From path[0] (a viewpoint's walk node) towards path.back(): the walk node farthest along
// the path within `spacing` that a straight sweep reaches; else the node within `spacing`
// nearest path.back() (and nearer than path[0]) that a sweep reaches. -1 when none.
int advance(const BuildContext& c, const WalkGraph& g, const std::vector<int>& path,
            const std::vector<int>& nodeViewpoint) {
  const Vec3f start = g.nodes[size_t(path[0])].floor;
  const Vec3f goal = g.nodes[size_t(path.back())].floor;
  for (int k = int(path.size()) - 2; k >= 1; --k) {
    const Vec3f f = g.nodes[size_t(path[size_t(k)])].floor;
    if (dist3(start, f) > c.o.spacing || nodeViewpoint[size_t(path[size_t(k)])] >= 0) continue;
    if (c.sweep(start, f)) return path[size_t(k)];
  }
  // Off the path: nodes of the region around the start, nearest the goal first.
  const int region = g.nodes[size_t(path[0])].region;
  const double startGap = dist3(start, goal);
  std::vector<std::pair<double, int>> around;
  for (size_t u = 0; u < g.nodes.size(); ++u) {
    const WalkNode& n = g.nodes[u];
    if (n.region != region || nodeViewpoint[u] >= 0) continue;
    if (dist3(start, n.floor) > c.o.spacing) continue;
    const double gap = dist3(n.floor, goal);
    if (gap < startGap - 0.1) around.push_back({gap, int(u)});
  }
  std::sort(around.begin(), around.end());
  constexpr size_t kMaxTries = 64;
  for (size_t k = 0; k < std::min(kMaxTries, around.size()); ++k) {
    if (c.sweep(start, g.nodes[size_t(around[k].second)].floor)) return around[k].second;
  }
  return -1;
}

// Joins graph pieces that lie in one walkable region by adding viewpoints along the
// walkable (grid) path between them. Returns the number of viewpoints added.
int repair(const BuildContext& c, const WalkGraph& g, Draft& d) {
  const size_t budget = std::max<size_t>(16, 2 * d.node.size());
  int added = 0;
  std::set<std::pair<int, int>> stuck;  // (piece representative, size) that could not advance
  // Paths keep off the edges of the walkable area, where straight sweeps fail most: steps
  // into a cell with fewer than 8 walkable neighbours cost three times their length.
  WalkGraph careful = g;
  for (size_t u = 0; u < g.nodes.size(); ++u) {
    for (size_t e = g.offsets[u]; e < g.offsets[u + 1]; ++e) {
      const size_t v = size_t(g.targets[e]);
      if (g.offsets[v + 1] - g.offsets[v] < 8) careful.weights[e] *= 3.0;
    }
  }
  std::vector<int> nodeViewpoint(g.nodes.size(), -1);
  for (int v = 0; v < int(d.node.size()); ++v) nodeViewpoint[size_t(d.node[size_t(v)])] = v;
  while (size_t(added) < budget) {
    const std::vector<int> comp = componentsOf(d);
    // The smallest piece (by viewpoints) of a region with several pieces.
    std::map<int, std::set<int>> piecesOfRegion;
    std::map<int, int> pieceSize;
    for (size_t v = 0; v < comp.size(); ++v) {
      piecesOfRegion[d.region[v]].insert(comp[v]);
      ++pieceSize[comp[v]];
    }
    int chosen = -1;
    for (const auto& [region, pieces] : piecesOfRegion) {
      if (pieces.size() < 2) continue;
      for (int p : pieces) {
        if (stuck.count({p, pieceSize[p]})) continue;
        if (chosen < 0 || pieceSize[p] < pieceSize[chosen]) chosen = p;
      }
    }
    if (chosen < 0) break;
    // Grid path from the chosen piece to the nearest viewpoint of another piece.
    std::vector<double> dist(g.nodes.size(), kInf);
    std::vector<int> owner(g.nodes.size(), -1), pred(g.nodes.size(), -1);
    std::vector<std::pair<int, int>> sources;
    for (size_t v = 0; v < comp.size(); ++v) {
      if (comp[v] == chosen) sources.push_back({d.node[v], int(v)});
    }
    relax(careful, dist, owner, sources, &pred);
    int target = -1;
    double best = kInf;
    const int region = d.region[size_t(sources[0].second)];
    for (size_t v = 0; v < comp.size(); ++v) {
      if (comp[v] == chosen || d.region[v] != region) continue;
      const double dv = dist[size_t(d.node[v])];
      if (dv < best) {
        best = dv;
        target = int(v);
      }
    }
    if (target < 0) {
      stuck.insert({chosen, pieceSize[chosen]});
      continue;
    }
    std::vector<int> path;  // walk nodes from the chosen piece to the target
    for (int u = d.node[size_t(target)]; u >= 0; u = pred[size_t(u)]) path.push_back(u);
    std::reverse(path.begin(), path.end());
    // A new viewpoint that a straight sweep reaches from one end of the path, closer to the
    // other end: from the chosen piece first, else from the target's side.
    int placed = advance(c, g, path, nodeViewpoint);
    if (placed < 0) {
      std::reverse(path.begin(), path.end());
      placed = advance(c, g, path, nodeViewpoint);
    }
    if (placed < 0) {
      stuck.insert({chosen, pieceSize[chosen]});
      continue;
    }
    const int v = int(d.node.size());
    d.node.push_back(placed);
    d.region.push_back(region);
    d.adj.emplace_back();
    nodeViewpoint[size_t(placed)] = v;
    connectNew(c, g, d, v);
    ++added;
  }
  return added;
}

// Drops pieces of at most `maxSize` viewpoints that are not their region's largest piece.
// Returns the number of viewpoints dropped.
int dropStranded(Draft& d, int maxSize) {
  const std::vector<int> comp = componentsOf(d);
  std::map<int, int> size;
  for (int c : comp) ++size[c];
  std::map<int, int> largest;  // region -> its largest piece
  for (size_t v = 0; v < comp.size(); ++v) {
    auto [it, fresh] = largest.emplace(d.region[v], comp[v]);
    if (!fresh && size[comp[v]] > size[it->second]) it->second = comp[v];
  }
  std::vector<int> renumber(comp.size(), -1);
  Draft kept;
  for (size_t v = 0; v < comp.size(); ++v) {
    if (comp[v] != largest[d.region[v]] && size[comp[v]] <= maxSize) continue;
    renumber[v] = int(kept.node.size());
    kept.node.push_back(d.node[v]);
    kept.region.push_back(d.region[v]);
  }
  kept.adj.resize(kept.node.size());
  for (size_t v = 0; v < comp.size(); ++v) {
    if (renumber[v] < 0) continue;
    for (int b : d.adj[v]) {
      if (renumber[size_t(b)] >= 0) kept.adj[size_t(renumber[v])].insert(renumber[size_t(b)]);
    }
  }
  const int dropped = int(d.node.size() - kept.node.size());
  d = std::move(kept);
  return dropped;
}

// Drops redundant edges (see GraphBuildOptions::pruneAngle, maxDegree) without changing
// connectivity. Returns the number removed.
int prune(const std::vector<Vec3f>& cams, std::vector<std::set<int>>& adj, double pruneAngleDeg,
          int pruneAboveDegree, int maxDegree) {
  struct E {
    double len;
    int a, b;
  };
  std::vector<E> edges;
  for (int a = 0; a < int(adj.size()); ++a) {
    for (int b : adj[size_t(a)]) {
      if (a < b) edges.push_back({dist3(cams[size_t(a)], cams[size_t(b)]), a, b});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const E& x, const E& y) {
    if (x.len != y.len) return x.len > y.len;
    return std::make_pair(x.a, x.b) < std::make_pair(y.a, y.b);
  });
  auto len = [&](int a, int b) { return dist3(cams[size_t(a)], cams[size_t(b)]); };
  int removed = 0;
  const double cosLimit = std::cos(pruneAngleDeg * 3.14159265358979323846 / 180.0);
  // Longest first: every removed edge keeps a two-edge detour of shorter edges, so the
  // connectivity is unchanged (by induction on length).
  for (const E& e : edges) {
    if (int(std::min(adj[size_t(e.a)].size(), adj[size_t(e.b)].size())) <= pruneAboveDegree) continue;
    bool redundant = false;
    for (int m : adj[size_t(e.a)]) {
      if (m == e.b || !adj[size_t(e.b)].count(m)) continue;
      const double la = len(e.a, m), lb = len(m, e.b);
      if (!(la < e.len && lb < e.len)) continue;
      const Vec3f& pm = cams[size_t(m)];
      const double ax = double(cams[size_t(e.a)].x()) - pm.x(), ay = double(cams[size_t(e.a)].y()) - pm.y(),
                   az = double(cams[size_t(e.a)].z()) - pm.z();
      const double bx = double(cams[size_t(e.b)].x()) - pm.x(), by = double(cams[size_t(e.b)].y()) - pm.y(),
                   bz = double(cams[size_t(e.b)].z()) - pm.z();
      const double cosAngle = (ax * bx + ay * by + az * bz) / (la * lb);
      if (cosAngle <= cosLimit) {
        redundant = true;
        break;
      }
    }
    if (redundant) {
      adj[size_t(e.a)].erase(e.b);
      adj[size_t(e.b)].erase(e.a);
      ++removed;
    }
  }
  // Degree cap: the longest edges of crowded viewpoints, when a detour remains.
  auto connectedWithout = [&](int a, int b) {
    std::vector<char> seen(adj.size(), 0);
    std::vector<int> stack{a};
    seen[size_t(a)] = 1;
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      for (int v : adj[size_t(u)]) {
        if ((u == a && v == b) || (u == b && v == a) || seen[size_t(v)]) continue;
        if (v == b) return true;
        seen[size_t(v)] = 1;
        stack.push_back(v);
      }
    }
    return false;
  };
  if (maxDegree > 0) {
    for (const E& e : edges) {  // longest first
      if (!adj[size_t(e.a)].count(e.b)) continue;
      const size_t da = adj[size_t(e.a)].size(), db = adj[size_t(e.b)].size();
      if (std::max(da, db) <= size_t(maxDegree) || std::min(da, db) <= size_t(std::max(2, pruneAboveDegree))) continue;
      if (!connectedWithout(e.a, e.b)) continue;
      adj[size_t(e.a)].erase(e.b);
      adj[size_t(e.b)].erase(e.a);
      ++removed;
    }
  }
  return removed;
}

}  // namespace

std::string builtViewpointId(const std::string& scan, uint64_t seed, int index) {
  const uint64_t base = mix64(fnv1a(scan) ^ mix64(seed));
  const uint64_t hi = mix64(base + 2 * uint64_t(index) + 1);
  const uint64_t lo = mix64(hi ^ (base + 2 * uint64_t(index) + 2));
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(hi),
                static_cast<unsigned long long>(lo));
  return buf;
}

GraphBuildResult buildNavGraph(std::shared_ptr<const scene::Scene> scene, const scene::Robot& robot,
                               const GraphBuildOptions& options, const std::string& scan) {
  if (!scene) throw InvalidArgument("navgraph build: null scene");
  Stopwatch clock;
  const RayCaster rays(std::move(scene));
  GraphBuildResult r = buildNavGraph(rays, robot, options, scan);
  r.seconds = clock.seconds();
  return r;
}

GraphBuildResult buildNavGraph(const RayCaster& rays, const scene::Robot& robot, const GraphBuildOptions& o,
                               const std::string& scan) {
  Stopwatch total;
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(o.spacing)) throw InvalidArgument("navgraph build: spacing must be positive");
  if (!positive(o.maxEdge)) throw InvalidArgument("navgraph build: maxEdge must be positive");
  if (!positive(o.cell)) throw InvalidArgument("navgraph build: cell must be positive");
  if (!positive(o.coverFactor)) throw InvalidArgument("navgraph build: coverFactor must be positive");
  if (!positive(robot.baseRadius) || !positive(robot.bodyHeight) || !(robot.maxStep >= 0) ||
      !positive(robot.cameraHeight)) {
    throw InvalidArgument("navgraph build: robot '" + robot.name +
                          "' needs positive radius, body height and camera height");
  }
  const BuildContext c{rays, robot, o, float(robot.baseRadius), float(robot.bodyHeight), float(robot.maxStep)};
  GraphBuildResult r;

  // 1. Walkability grid and its regions.
  Stopwatch stage;
  WalkGraph g = buildWalkGraph(c);
  r.walkableCells = int(g.nodes.size());
  {
    Dsu dsu(g.nodes.size());
    for (size_t u = 0; u < g.nodes.size(); ++u) {
      for (size_t e = g.offsets[u]; e < g.offsets[u + 1]; ++e) dsu.unite(int(u), g.targets[e]);
    }
    std::map<int, int> regionOfRoot;  // roots are each region's smallest node
    std::vector<int> count, roofed;
    for (size_t u = 0; u < g.nodes.size(); ++u) {
      const int root = dsu.find(int(u));
      auto [it, fresh] = regionOfRoot.emplace(root, int(count.size()));
      if (fresh) {
        count.push_back(0);
        roofed.push_back(0);
      }
      g.nodes[u].region = it->second;
      ++count[size_t(it->second)];
      roofed[size_t(it->second)] += g.nodes[u].roofed ? 1 : 0;
    }
    // Keep regions large and roofed enough; renumber them densely.
    std::vector<int> keep(count.size(), -1);
    const double cellArea = o.cell * o.cell;
    for (size_t k = 0; k < count.size(); ++k) {
      const bool big = double(count[k]) * cellArea >= o.minRegionArea;
      const bool roof = double(roofed[k]) >= o.minRoofedFraction * double(count[k]);
      if (big && roof) {
        keep[k] = r.regions++;
        r.walkableArea += double(count[k]) * cellArea;
      } else {
        ++r.droppedRegions;
      }
    }
    for (auto& n : g.nodes) n.region = keep[size_t(n.region)];
  }
  r.gridSeconds = stage.seconds();

  // 2. Farthest-point sampling over geodesic (grid) distances, one seeded start per region.
  stage.reset();
  Draft d;
  {
    std::vector<std::vector<int>> regionNodes(size_t(r.regions));
    for (size_t u = 0; u < g.nodes.size(); ++u) {
      if (g.nodes[u].region >= 0) regionNodes[size_t(g.nodes[u].region)].push_back(int(u));
    }
    std::vector<double> dist(g.nodes.size(), kInf);
    std::vector<int> owner(g.nodes.size(), -1);
    for (int k = 0; k < r.regions; ++k) {
      const auto& nodes = regionNodes[size_t(k)];
      const uint64_t h = mix64(mix64(o.seed) ^ (uint64_t(k) * 0x9e3779b97f4a7c15ull + 1));
      const int start = nodes[size_t(h % nodes.size())];
      d.node.push_back(start);
      d.region.push_back(k);
      relax(g, dist, owner, {{start, int(d.node.size()) - 1}});
    }
    const double cover = o.coverFactor * o.spacing;
    for (;;) {
      int far = -1;
      double farDist = -1;
      for (size_t u = 0; u < g.nodes.size(); ++u) {
        if (g.nodes[u].region >= 0 && dist[u] > farDist) {
          farDist = dist[u];
          far = int(u);
        }
      }
      if (far < 0 || farDist < cover) break;
      d.node.push_back(far);
      d.region.push_back(g.nodes[size_t(far)].region);
      relax(g, dist, owner, {{far, int(d.node.size()) - 1}});
    }
    // 3. Geodesic Lloyd: move each viewpoint to the cell of its Voronoi region nearest the
    // region's centroid.
    for (int it = 0; it < o.lloydIterations; ++it) {
      std::fill(dist.begin(), dist.end(), kInf);
      std::fill(owner.begin(), owner.end(), -1);
      std::vector<std::pair<int, int>> sources;
      for (int v = 0; v < int(d.node.size()); ++v) sources.push_back({d.node[size_t(v)], v});
      relax(g, dist, owner, sources);
      const size_t nv = d.node.size();
      std::vector<double> sx(nv, 0), sy(nv, 0), sz(nv, 0), sn(nv, 0);
      for (size_t u = 0; u < g.nodes.size(); ++u) {
        const int v = owner[u];
        if (v < 0) continue;
        sx[size_t(v)] += g.nodes[u].floor.x();
        sy[size_t(v)] += g.nodes[u].floor.y();
        sz[size_t(v)] += g.nodes[u].floor.z();
        sn[size_t(v)] += 1;
      }
      std::vector<double> best(nv, kInf);
      std::vector<int> next(d.node);
      for (size_t u = 0; u < g.nodes.size(); ++u) {
        const int v = owner[u];
        if (v < 0) continue;
        const double cx = sx[size_t(v)] / sn[size_t(v)], cy = sy[size_t(v)] / sn[size_t(v)],
                     cz = sz[size_t(v)] / sn[size_t(v)];
        const Vec3f& f = g.nodes[u].floor;
        const double e = (f.x() - cx) * (f.x() - cx) + (f.y() - cy) * (f.y() - cy) + (f.z() - cz) * (f.z() - cz);
        if (e < best[size_t(v)]) {
          best[size_t(v)] = e;
          next[size_t(v)] = int(u);
        }
      }
      if (next == d.node) break;
      d.node = std::move(next);
    }
  }
  r.samplingSeconds = stage.seconds();

  // 4. Candidate edges: straight clearance sweeps within maxEdge.
  stage.reset();
  d.adj.assign(d.node.size(), {});
  {
    std::vector<std::pair<int, int>> pairs;
    for (int a = 0; a < int(d.node.size()); ++a) {
      for (int b = a + 1; b < int(d.node.size()); ++b) {
        if (d.region[size_t(a)] != d.region[size_t(b)]) continue;
        if (dist3(g.nodes[size_t(d.node[size_t(a)])].floor, g.nodes[size_t(d.node[size_t(b)])].floor) >
            o.maxEdge) {
          continue;
        }
        pairs.push_back({a, b});
      }
    }
    std::vector<uint8_t> ok(pairs.size(), 0);
    parallelFor(pairs.size(), o.threads, [&](size_t k) {
      ok[k] = c.sweep(g.nodes[size_t(d.node[size_t(pairs[k].first)])].floor,
                      g.nodes[size_t(d.node[size_t(pairs[k].second)])].floor);
    });
    for (size_t k = 0; k < pairs.size(); ++k) {
      if (!ok[k]) continue;
      d.adj[size_t(pairs[k].first)].insert(pairs[k].second);
      d.adj[size_t(pairs[k].second)].insert(pairs[k].first);
    }
  }
  if (o.repair) r.repairViewpoints = repair(c, g, d);
  if (o.maxStranded > 0) r.strandedViewpoints = dropStranded(d, o.maxStranded);
  const int n = int(d.node.size());
  for (const auto& a : d.adj) r.candidateEdges += int(a.size());
  r.candidateEdges /= 2;
  std::vector<Vec3f> cams(static_cast<size_t>(n));
  for (int v = 0; v < n; ++v) cams[size_t(v)] = cameraOf(g, d, v, robot.cameraHeight);
  r.prunedEdges = prune(cams, d.adj, o.pruneAngle, o.pruneAboveDegree, o.maxDegree);
  r.edgeSeconds = stage.seconds();

  // 5. Viewpoints, line of sight, the graph.
  stage.reset();
  std::vector<Viewpoint> vps(static_cast<size_t>(n));
  std::unordered_set<std::string> ids;
  for (int v = 0; v < n; ++v) {
    Viewpoint& vp = vps[size_t(v)];
    std::string id = builtViewpointId(scan, o.seed, v);
    for (int salt = 1; !ids.insert(id).second; ++salt) id = builtViewpointId(scan, o.seed ^ mix64(uint64_t(salt)), v);
    vp.id = id;
    vp.index = v;
    const Vec3f f = g.nodes[size_t(d.node[size_t(v)])].floor;
    const double x = round4(f.x()), y = round4(f.y()), z = round4(double(f.z()) + robot.cameraHeight);
    // Matterport's skybox frame (as real scans: world z = -skybox y), so that skybox face 0
    // is the ceiling, faces 1..4 look along headings 0, 90, 180, 270 degrees, 5 the floor.
    vp.pose << -1, 0, 0, x, 0, 0, -1, y, 0, -1, 0, z, 0, 0, 0, 1;
    vp.position = {x, y, z};
    vp.height = robot.cameraHeight;
    vp.hasHeight = true;
    vp.included = true;
    r.floors.push_back(f);
    r.viewpointRegion.push_back(d.region[size_t(v)]);
  }
  std::vector<uint8_t> unobstructed(size_t(n) * size_t(n), 0), visible(size_t(n) * size_t(n), 0);
  for (int a = 0; a < n; ++a) {
    for (int b : d.adj[size_t(a)]) unobstructed[size_t(a) * size_t(n) + size_t(b)] = 1;
  }
  std::vector<std::pair<int, int>> pairs;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) pairs.push_back({a, b});
  }
  std::vector<uint8_t> seen(pairs.size(), 0);
  parallelFor(pairs.size(), o.threads, [&](size_t k) {
    const Vec3& pa = vps[size_t(pairs[k].first)].position;
    const Vec3& pb = vps[size_t(pairs[k].second)].position;
    seen[k] = !rays.occluded({float(pa.x()), float(pa.y()), float(pa.z())}, {float(pb.x()), float(pb.y()), float(pb.z())});
  });
  for (size_t k = 0; k < pairs.size(); ++k) {
    if (!seen[k]) continue;
    visible[size_t(pairs[k].first) * size_t(n) + size_t(pairs[k].second)] = 1;
    visible[size_t(pairs[k].second) * size_t(n) + size_t(pairs[k].first)] = 1;
  }
  r.graph = NavGraph::fromData(scan, std::move(vps), std::move(unobstructed), std::move(visible));
  {
    Dsu dsu(static_cast<size_t>(n));
    for (const auto& e : r.graph->edges()) dsu.unite(e.a, e.b);
    for (int v = 0; v < n; ++v) r.components += dsu.find(v) == v ? 1 : 0;
  }
  r.visibleSeconds = stage.seconds();
  r.seconds = total.seconds();
  return r;
}

}  // namespace justask::navgraph
