#pragma once
// Small graphs for simulator and candidate tests.

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "justask/navgraph/nav_graph.h"

namespace justask::navgraph::fixtures {

inline Viewpoint makeViewpoint(const std::string& id, double x, double y, double z, bool included = true) {
  Viewpoint v;
  v.id = id;
  v.position = {x, y, z};
  v.pose << 1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, z, 0, 0, 0, 1;
  v.height = 1.5;
  v.hasHeight = true;
  v.included = included;
  return v;
}

/// A star: centre "o" at the origin, unobstructed to every other viewpoint (both ways).
inline std::shared_ptr<const NavGraph> star(const std::string& scan, std::vector<Viewpoint> around) {
  std::vector<Viewpoint> vps{makeViewpoint("o", 0, 0, 1.5)};
  for (auto& v : around) vps.push_back(v);
  const size_t n = vps.size();
  std::vector<uint8_t> unob(n * n, 0);
  for (size_t j = 1; j < n; ++j) unob[j] = unob[j * n] = 1;
  return NavGraph::fromData(scan, std::move(vps), std::move(unob));
}

/// Line a(0,0) - b(0,2) - c(0,4), with d at (3,2) beside b; all 1.5 m high.
inline std::shared_ptr<const NavGraph> line(const std::string& scan = "line") {
  std::vector<Viewpoint> vps{makeViewpoint("a", 0, 0, 1.5), makeViewpoint("b", 0, 2, 1.5),
                             makeViewpoint("c", 0, 4, 1.5), makeViewpoint("d", 3, 2, 1.5),
                             makeViewpoint("x", 0, -2, 1.5, false)};
  const size_t n = vps.size();
  std::vector<uint8_t> unob(n * n, 0);
  auto link = [&](size_t i, size_t j) { unob[i * n + j] = unob[j * n + i] = 1; };
  link(0, 1);
  link(1, 2);
  link(1, 3);
  link(0, 4);
  return NavGraph::fromData(scan, std::move(vps), std::move(unob));
}

/// A star with `count` neighbours at random positions (up to 5 m away, +-1 m in height).
inline std::shared_ptr<const NavGraph> randomStar(const std::string& scan, uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> xy(-5, 5), z(-1, 1);
  std::vector<Viewpoint> around;
  for (int i = 0; i < count; ++i) {
    around.push_back(makeViewpoint("n" + std::to_string(i), xy(rng), xy(rng), 1.5 + z(rng)));
  }
  return star(scan, around);
}

/// A set holding only line().
inline std::shared_ptr<const NavGraphSet> lineSet() {
  auto set = std::make_shared<NavGraphSet>();
  set->add(line());
  return set;
}

}  // namespace justask::navgraph::fixtures
