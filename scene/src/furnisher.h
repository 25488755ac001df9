#pragma once
// The Furnisher: puts the furniture of one room in place, by room type. Its item geometry and
// room recipes are defined in the furniture_*.cpp files named below.

#include <algorithm>
#include <array>
#include <optional>
#include <random>
#include <vector>

#include "furniture.h"
#include "furniture_object.h"
#include "furniture_planner.h"
#include "justask/scene/mesh_builder.h"
#include "justask/scene/scene.h"
#include "random.h"
#include "textures.h"

namespace justask::scene::furniture {

/// Furnishes one room: item geometry and the recipe of each room type.
class Furnisher {
 public:
  Furnisher(const RoomSpace& room, const HouseStyle& st, std::mt19937_64& rng, MeshBuilder& mb,
            std::vector<SceneObject>& objects);

  void run();

 private:
  ObjectBuilder obj(const char* category, const Frame& f) {
    return ObjectBuilder(mb_, objects_, room_.room, category, f);
  }
  int accent() { return st_.accents.empty() ? st_.metal : pickOne(rng_, st_.accents); }
  int fabric() { return st_.fabrics.empty() ? st_.bedding : pickOne(rng_, st_.fabrics); }
  float H() const { return planner_.height(); }
  float area() const {
    const Rect& in = room_.interior;
    return (in.x1 - in.x0) * (in.y1 - in.y0);
  }
  float minSide() const {
    const Rect& in = room_.interior;
    return std::min(in.x1 - in.x0, in.y1 - in.y0);
  }
  float maxSide() const {
    const Rect& in = room_.interior;
    return std::max(in.x1 - in.x0, in.y1 - in.y0);
  }

  /// Finds a wall slot for (hx, hy, z0..z1) and occupies it.
  std::optional<Slot> place(WallSpec spec);
  std::optional<Slot> placeSimple(float hx, float hy, float z1, Mount mount, WallSpec::Pref pref = WallSpec::Any,
                                  float z0 = 0, float gap = 0.02f);

  // ---- item geometry; every frame has its origin at the footprint centre on the floor, the
  // back (wall side) at local -hy and the front at +hy ----

  // Beds, seating, tables and storage (furniture_items.cpp).
  void pillow(const Frame& f, float lx, float ly, float lz, float rx, float ry, float rz, int mat);
  void bed(const Slot& s, float w, float l, bool nightstands);
  /// Drawers (chest_of_drawers) of half width hx, half depth hy, height h.
  void chest(const Frame& f, float hx, float hy, float h, int rows, int cols, int mat, const char* category = "chest_of_drawers");
  /// A cabinet with doors (wardrobe, sideboard, kitchen cabinet) of half extents hx, hy, height h.
  void cabinet(const Frame& f, float hx, float hy, float h, int doors, int mat, float z0 = 0, bool plinth = true);
  void chair(const Frame& f, int mat, bool cushion, float seatH = 0.46f);
  void armchair(const Frame& f, float hx, float hy, int mat);
  void sofa(const Frame& f, float w, float d, int mat);
  void table(const Frame& f, float hx, float hy, float h, int mat, bool round, bool shelf = false);
  void bookcase(const Frame& f, float hx, float hy, float h, int mat);
  void stool(const Frame& f, float h, int mat);
  void officeChair(const Frame& f);
  void bench(const Frame& f, float hx, float hy, float h);
  void pouf(const Frame& f, float r, float h);
  void hangingClothes(ObjectBuilder& o, float x0, float x1, float ly, float zRod);
  /// A closet system: shelving with a rail of hanging clothes and boxes on the top shelf.
  void closetUnit(const Slot& s, float hx, float hy, float h);

  // Bathroom and kitchen fixtures, appliances and screens (furniture_fixtures.cpp).
  void fireplace(const Slot& s, float w, float d, float h);
  void toilet(const Frame& f);
  void faucet(ObjectBuilder& o, float x, float y, float z, float reach);
  /// A vanity: cabinet with a top, and a basin (sink) on it.
  void vanity(const Slot& s, float hx, float hy);
  void pedestalSink(const Frame& f);
  void bathtub(const Frame& f, float hx, float hy);
  /// A shower in a corner: tray, glass on the open sides, a head on the back wall.
  void shower(const Slot& s, float hx, float hy, int cornerSide);
  void towelRail(const Frame& f, float w, float zRail);
  void towelStack(const Frame& f, float lx, float ly, float z, float hx, float hy);
  void fridge(const Frame& f, float hx, float hy, float h);
  void washer(const Frame& f, float hx, float hy, float h);
  void tv(const Frame& f, float w, float z0, bool stand);
  void monitor(const Frame& f, float z, float w);
  void keyboard(const Frame& f, float ly, float z);

  // Small objects, plants, pictures, mirrors, curtains and coat hooks (furniture_decor.cpp).
  void vase(const Frame& f, float lx, float ly, float z);
  /// Plates, glasses and cutlery at table-local places (x, y) facing (dx, dy) (unit, towards
  /// the table centre) on a top at height z (one object).
  void tableSettings(const Frame& f, const std::vector<std::array<float, 4>>& places, float z);
  void fruitBowl(const Frame& f, float lx, float ly, float z);
  void bottles(const Frame& f, float lx, float ly, float z, int n);
  void pots(const Frame& f, float z);
  void bookStack(const Frame& f, float lx, float ly, float z);
  void basket(const Frame& f, float lx, float ly, float z, float r, float h);
  void storageBoxes(const Frame& f, float lx, float ly, float z, float hx, float hy, int n, float maxH);
  void plant(const Frame& f, float lz, float height, float radius);
  void floorPlant();
  /// A framed canvas (or mirror) hanging with its back at local -hy; bottom z0, size w x h.
  void framed(const Frame& f, float hy, float z0, float w, float h, int canvas, int frameMat, const char* category);
  void picture(float zCenter = -1);
  /// A picture centred above the slot's object at height z0.
  void pictureAbove(const Slot& below, float z0, float maxW);
  void mirrorAbove(const Slot& below, float z0, float w, float h);
  void mirrorOnWall(float z0, float w, float h);
  /// A wall clock high on a wall.
  void wallClock();
  void curtains();
  /// Coat hooks on a wall with coats hanging (furniture + clothes).
  void coatHooks();

  // Lights (furniture_lights.cpp).
  void tableLamp(const Frame& f, float z);
  void deskLamp(const Frame& f, float lx, float ly, float z);
  void floorLamp(const Frame& f);
  void ceilingLamps(int count);
  void ceilingLamp(float x, float y, bool pendant, float drop);

  // ---- rooms ----

  // Bedrooms, offices and closets (furniture_bedrooms.cpp).
  void bedroom();
  void deskCorner();
  void office();
  void closet();

  // Bathrooms, toilets and laundries (furniture_wet_rooms.cpp).
  void bathroom();
  void toiletRoom();
  void laundry();
  void bookcaseShelvesWithTowels(const Slot& s, float hx, float hy, float h);

  // Kitchens and dining rooms (furniture_kitchen.cpp).
  void kitchen();
  void diningRoom();
  /// A table with chairs around it, searched from (x, y) outwards; else a table against a
  /// wall with chairs on its free sides. Table widths maxW down to minW.
  bool diningSet(float x, float y, float minW, float maxW, int minChairs);
  /// The table of size w x d at f with chairs: `perSide` on the front (+y) side, as many on
  /// the back when `back`, one at each end when `ends`; places set, a bowl or vase.
  void seatTable(const Frame& f, float w, float d, bool round, int perSide, bool back, bool ends);

  // Living rooms, hallways, entryways and other rooms (furniture_living.cpp).
  void livingRoom(bool family);
  void hallway();
  void entryway();
  void generic();

  const RoomSpace& room_;
  const HouseStyle& st_;
  std::mt19937_64& rng_;
  MeshBuilder& mb_;
  std::vector<SceneObject>& objects_;
  FurniturePlanner planner_;
  int wood_ = 0, otherWood_ = 0, fabric_ = 0, accent_ = 0;
};

}  // namespace justask::scene::furniture
