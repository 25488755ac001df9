#include "justask/navgraph/synthetic.h"

#include <cmath>
#include <cstdio>
#include <random>

#include "justask/core/error.h"
#include "justask/navgraph/camera.h"

namespace justask::navgraph {

namespace {
std::string hexId(std::mt19937_64& rng) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(rng()),
                static_cast<unsigned long long>(rng()));
  return buf;
}
}  // namespace

std::shared_ptr<const NavGraph> makeSyntheticGraph(const std::string& scan, uint64_t seed,
                                                   int roomsX, int roomsY) {
  if (roomsX < 1 || roomsY < 1) throw InvalidArgument("synthetic graph needs at least one room");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  const double roomSize = 4.0, camera = 1.5;
  std::vector<Viewpoint> vps;
  // Room (rx, ry) holds viewpoints (rx*2 + cx, ry*2 + cy), cx, cy in {0, 1}.
  const int gw = roomsX * 2, gh = roomsY * 2;
  auto cell = [&](int gx, int gy) { return gy * gw + gx; };
  for (int gy = 0; gy < gh; ++gy) {
    for (int gx = 0; gx < gw; ++gx) {
      Viewpoint v;
      v.id = hexId(rng);
      v.position = {gx * roomSize / 2 + 1.0 + jitter(rng), gy * roomSize / 2 + 1.0 + jitter(rng), camera};
      v.height = camera;
      v.hasHeight = true;
      v.included = true;
      vps.push_back(v);
    }
  }
  // One excluded duplicate, as Matterport scans have overlapping panoramas.
  Viewpoint dup = vps[0];
  dup.id = hexId(rng);
  dup.position.x += 0.2;
  dup.included = false;
  vps.push_back(dup);
  const size_t n = vps.size();
  for (auto& v : vps) {
    v.pose = {1, 0, 0, v.position.x, 0, 1, 0, v.position.y, 0, 0, 1, v.position.z, 0, 0, 0, 1};
  }
  std::vector<uint8_t> unob(n * n, 0), vis(n * n, 0);
  auto link = [&](int a, int b) {
    unob[size_t(a) * n + size_t(b)] = unob[size_t(b) * n + size_t(a)] = 1;
  };
  for (int gy = 0; gy < gh; ++gy) {
    for (int gx = 0; gx < gw; ++gx) {
      const int rx = gx / 2, ry = gy / 2;
      // Within a room: everything is connected (including diagonals).
      for (int oy = 0; oy < gh; ++oy) {
        for (int ox = 0; ox < gw; ++ox) {
          if (ox / 2 == rx && oy / 2 == ry && cell(ox, oy) > cell(gx, gy)) link(cell(gx, gy), cell(ox, oy));
        }
      }
    }
  }
  // Doorways: a spanning set of doors between neighbouring rooms, plus a few extra.
  std::uniform_int_distribution<int> side(0, 1);
  for (int ry = 0; ry < roomsY; ++ry) {
    for (int rx = 0; rx < roomsX; ++rx) {
      if (rx + 1 < roomsX && (ry == 0 || side(rng))) {
        const int cy = ry * 2 + side(rng);
        link(cell(rx * 2 + 1, cy), cell(rx * 2 + 2, cy));
      }
      if (ry + 1 < roomsY && (rx == 0 || side(rng))) {
        const int cx = rx * 2 + side(rng);
        link(cell(cx, ry * 2 + 1), cell(cx, ry * 2 + 2));
      }
    }
  }
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const double dx = vps[i].position.x - vps[j].position.x, dy = vps[i].position.y - vps[j].position.y;
      vis[i * n + j] = unob[i * n + j] || std::sqrt(dx * dx + dy * dy) < 3.5;
    }
  }
  return NavGraph::fromData(scan, std::move(vps), std::move(unob), std::move(vis));
}

void sampleSyntheticTasks(const NavGraph& graph, int count, uint64_t seed, TaskSet& tasks,
                          int firstPathId) {
  std::mt19937_64 rng(seed);
  std::vector<int> included;
  for (const auto& v : graph.viewpoints()) {
    if (v.included) included.push_back(v.index);
  }
  std::uniform_int_distribution<size_t> pick(0, included.size() - 1);
  std::uniform_real_distribution<double> heading(0.0, 2 * kPi);
  int made = 0;
  for (int attempt = 0; made < count && attempt < count * 200; ++attempt) {
    const int a = included[pick(rng)], b = included[pick(rng)];
    const auto path = graph.shortestPath(a, b);
    if (path.size() < 5 || path.size() > 7) continue;
    R2RTask t;
    t.pathId = std::to_string(firstPathId + made);
    t.scan = graph.scan();
    for (int v : path) t.path.push_back(graph.viewpoint(v).id);
    t.heading = std::round(heading(rng) * 1000) / 1000;
    t.distance = std::round(graph.distance(a, b) * 100) / 100;
    t.instructions = {"Walk through " + std::to_string(path.size() - 1) +
                      " viewpoints to the goal and stop there."};
    tasks.add(std::move(t));
    ++made;
  }
  if (made < count) {
    throw InvalidArgument("scan '" + graph.scan() + "': could only sample " + std::to_string(made) +
                          " of " + std::to_string(count) + " tasks with 4 to 6 edges");
  }
}

}  // namespace justask::navgraph
