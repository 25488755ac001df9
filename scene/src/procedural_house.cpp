// Procedural Matterport-style houses.
//
// Floor plan ("spine" plan): the footprint [0, W] x [0, D] is cut into a band along x (the
// hallway; in two-floor houses a wide stair hall on the ground floor and a gallery hallway
// upstairs) with a strip of rooms on each side, every strip room touching the band. A strip is
// a sequence of modules: a room spanning the strip's depth, kitchen + dining, entry + living, or
// a through room with a column of two small cells (closet in front of an ensuite bathroom,
// toilet in front of a storage closet, ...). The modules are split between the two strips so
// that their lengths can match (every split tried, most even first), then stretched within
// per-type width ranges to one length. One-floor houses add a public wing at x < Wp (living,
// kitchen, dining, entry in one or two rows) that the hallway runs into; when the private rooms
// do not split evenly, the living room (or kitchen + dining) moves from the wing into a strip.
// Two-floor houses stack two identical footprints; the straight staircase runs along the middle
// of the ground-floor band (walkways on both sides) and arrives in the upstairs hallway, whose
// floor has the stairwell opening with a guard railing.
// Doorways: a minimum spanning tree over the rooms' shared walls, weighted by room types
// (closets and ensuites open into their bedroom, kitchen next to dining, everything else off the
// hallway), small rooms attached as leaves, plus a few extra loops between open rooms. Closable
// doorways sit near a corner of the room their leaf opens into, hinged on that side.

#include "justask/scene/procedural_house.h"

#include <memory>
#include <random>
#include <string>

#include "floor_planner.h"
#include "house_builder.h"

namespace justask::scene {

std::string defaultScanName(uint64_t seed) { return "house" + std::to_string(seed); }

HousePlan planHouse(const HouseOptions& options) {
  std::mt19937_64 rng(options.seed);
  return house::FloorPlanner(options, rng).run();
}

std::shared_ptr<const Scene> generateHouse(const HouseOptions& options) {
  std::mt19937_64 rng(options.seed);
  const HousePlan plan = house::FloorPlanner(options, rng).run();
  auto scene = std::make_shared<Scene>();
  scene->name = plan.scan;
  scene->source = plan.scan + " (procedural house, seed " + std::to_string(options.seed) + ")";
  house::HouseBuilder(plan, options, rng, *scene).run();
  scene->finalize();
  return scene;
}

}  // namespace justask::scene
