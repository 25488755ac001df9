// Furniture of the procedural houses. Each item is built in a local frame whose origin is the
// centre of its footprint on the floor, local +y its front (away from the wall it stands
// against), metres. A FurniturePlanner keeps the room's occupied boxes, the wall openings and a
// 10 cm walkability grid, and finds wall slots / free spots that stay out of keepClear, off other
// furniture (in 3D, so pictures hang above sofas), away from doorways (and windows for tall
// or wall-mounted things), and that keep every keepClear area reachable for the robot.

#include "furniture.h"

#include <optional>

#include "furnisher.h"
#include "random.h"

namespace justask::scene::furniture {

Furnisher::Furnisher(const RoomSpace& room, const HouseStyle& st, std::mt19937_64& rng, MeshBuilder& mb,
                     std::vector<SceneObject>& objects)
    : room_(room), st_(st), rng_(rng), mb_(mb), objects_(objects), planner_(room) {
  wood_ = chance24(rng_, 0.5f) ? st.lightWood : st.darkWood;
  otherWood_ = wood_ == st.lightWood ? st.darkWood : st.lightWood;
  fabric_ = st.fabrics.empty() ? st.bedding : pickOne(rng_, st.fabrics);
  accent_ = st.accents.empty() ? st.metal : pickOne(rng_, st.accents);
}

void Furnisher::run() {
  switch (room_.code) {
    case 'b': bedroom(); break;
    case 'a': bathroom(); break;
    case 't': toiletRoom(); break;
    case 'k': kitchen(); break;
    case 'l': livingRoom(false); break;
    case 'f': livingRoom(true); break;
    case 'v': livingRoom(true); break;
    case 'd': diningRoom(); break;
    case 'h': hallway(); break;
    case 'o': office(); break;
    case 'c': closet(); break;
    case 'j': laundry(); break;
    case 'e': entryway(); break;
    default: generic(); break;
  }
}

std::optional<Slot> Furnisher::place(WallSpec spec) {
  auto s = planner_.findWall(spec, rng_);
  if (s) planner_.occupy(s->foot, spec.z0, spec.z1, spec.mount);
  return s;
}

std::optional<Slot> Furnisher::placeSimple(float hx, float hy, float z1, Mount mount, WallSpec::Pref pref,
                                           float z0, float gap) {
  WallSpec s;
  s.hx = hx;
  s.hy = hy;
  s.z0 = z0;
  s.z1 = z1;
  s.mount = mount;
  s.pref = pref;
  s.gap = gap;
  return place(s);
}

}  // namespace justask::scene::furniture

namespace justask::scene {

void furnishRoom(const RoomSpace& room, const HouseStyle& style, std::mt19937_64& rng, MeshBuilder& mb,
                 std::vector<SceneObject>& objects) {
  const Rect& in = room.interior;
  if (!(in.x1 > in.x0 + 0.3f && in.y1 > in.y0 + 0.3f) || room.ceilingZ - room.floorZ < 1.5f) return;
  furniture::Furnisher(room, style, rng, mb, objects).run();
}

}  // namespace justask::scene
