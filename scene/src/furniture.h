#pragma once
// Parametric furniture and objects of the procedural houses, placed per room type.

#include <array>
#include <random>
#include <vector>

#include "justask/scene/mesh_builder.h"
#include "justask/scene/scene.h"
#include "textures.h"

namespace justask::scene {

/// An axis-aligned rectangle in the floor plane, metres: x0 < x1, y0 < y1.
struct Rect {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// A rectangular room to furnish. Walls stand on the rectangle's edges.
struct RoomSpace {
  int room = 0;            ///< index into Scene::rooms
  char code = '-';         ///< region code ('b' bedroom, 'k' kitchen, ...; see mpcat40.h)
  Rect interior;           ///< inside faces of the walls
  float floorZ = 0, ceilingZ = 2.6f;
  std::vector<Rect> keepClear;   ///< floor areas furniture must leave free (doorways, stairs, a walkway)
  std::vector<Rect> wallOpenings;  ///< doorway and window openings, as thin rects on the walls: no wall-mounted objects there
  // Optional (added by the furniture code).
  std::vector<Rect> windows;  ///< the window openings, thin rects on the walls (curtains hang beside them; low
                              ///< furniture may stand below them). Empty: a wallOpening that no keepClear rect
                              ///< touches is taken for a window, the others for doorways.
  float robotRadius = 0.25f;  ///< metres: furniture leaves every keepClear rect reachable for a disc this size
};

/// Adds the furniture and objects of one room (beds, chairs, sofa, tables, cabinets, sink,
/// toilet, bathtub, shower, counter, stool, tv_monitor, fireplace, plant, picture, shelving,
/// mirror, towel, appliances, lighting, ... by room type) to `mb`, and their SceneObject
/// records (index = position in `objects`, room = room.room) to `objects`. Triangles carry
/// SemanticIds{mpcat40 category, object index, room}. Furniture stands along the walls and
/// leaves keepClear free, so that the room stays walkable between its doorways.
void furnishRoom(const RoomSpace& room, const HouseStyle& style, std::mt19937_64& rng, MeshBuilder& mb,
                 std::vector<SceneObject>& objects);

}  // namespace justask::scene
