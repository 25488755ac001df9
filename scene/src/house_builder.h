#pragma once
// The house builder of the procedural houses: from the plan to the Scene. Walls, floors and
// ceilings in house_builder.cpp, doorways, windows and the staircase in house_fixtures.cpp,
// the rooms handed to the furniture code in house_furnish.cpp.

#include <random>
#include <vector>

#include "justask/scene/mesh_builder.h"
#include "justask/scene/procedural_house.h"
#include "justask/scene/scene.h"
#include "random.h"
#include "textures.h"

namespace justask::scene::house {

/// The hole a doorway or window cuts in the wall runs of its level: along the wall u0..u1,
/// heights zb..zt absolute.
struct WallCutout {
  int level;
  bool alongX;
  float line, u0, u1, zb, zt;
};

/// Builds a house's geometry and metadata from its plan: walls, floors, ceilings, doorways,
/// windows, stairs and furniture.
class HouseBuilder {
 public:
  HouseBuilder(const HousePlan& plan, const HouseOptions& opt, std::mt19937_64& rng, Scene& scene)
      : plan_(plan), opt_(opt), rng_(rng), s_(scene), mb_(scene), h_(0.5f * plan.wallThickness) {}

  void run();

 private:
  struct Look {
    int wall = 0, floor = 0;
  };

  int pick(const std::vector<int>& v, int fallback) {
    if (v.empty()) return fallback;
    return pickOne(rng_, v);
  }

  void chooseLooks();
  void collectCutouts();
  float wallTop(int level) const;
  void metadata();

  /// A wall run on centre line `line`, occupying [c0, c1] across it and [a, b] along it, from z0
  /// to z1, with this level's openings cut out.
  void wallRun(int level, bool alongX, float line, float c0, float c1, float a, float b, float z0, float z1,
               int material, const SemanticIds& sem);

  void walls(const PlanRoom& r);
  void floorAndCeiling(const PlanRoom& r);
  int addObject(int room, const char* category, const Vec3f& c, const Vec3f& a0, const Vec3f& a1, const Vec3f& half);

  /// An axis-aligned box given along / across a wall (u along, c across), heights absolute.
  void wallBox(bool alongX, float u0, float u1, float c0, float c1, float z0, float z1, int material,
               const SemanticIds& sem);

  Vec3f planPoint(bool alongX, float u, float c, float z) const { return alongX ? Vec3f{u, c, z} : Vec3f{c, u, z}; }

  void doorway(const PlanDoorway& d);
  void window(const PlanWindow& w);

  /// A railing run along x (alongX) or y at across-coordinates [c0, c1], from u0 to u1, standing
  /// on z0: posts, balusters, a bottom rail and a top rail.
  void guardRail(bool alongX, float u0, float u1, float c0, float c1, float z0, int material, const SemanticIds& sem);

  void stairs();

  // -------------------------------------------------------------------------------------------
  // Furniture.

  void furnish();

  const HousePlan& plan_;
  const HouseOptions& opt_;
  std::mt19937_64& rng_;
  Scene& s_;
  MeshBuilder mb_;
  float h_;
  HouseStyle style_;
  std::vector<Look> looks_;
  std::vector<WallCutout> cutouts_;
};

}  // namespace justask::scene::house
