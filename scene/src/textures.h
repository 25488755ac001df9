#pragma once
// Procedural textures and the per-house style (materials) of the procedural houses.

#include <memory>
#include <random>
#include <vector>

#include "justask/scene/mesh_builder.h"
#include "justask/scene/scene.h"

namespace justask::scene {

/// Wood: furniture grain; WoodPlanks: floor boards; Painting: a framed picture's canvas (not
/// seamless; map it once with UVs 0..1). Every other kind tiles seamlessly. Architecture
/// textures are designed to repeat once per metre (MeshBuilder uvScale 1).
enum class TextureKind { Wood, Tile, Carpet, Paint, Fabric, Marble, WoodPlanks, Brick, Painting };

/// A seamless size x size RGB texture of the given kind; colours and pattern scale vary with
/// `rng`. Deterministic for a given rng state.
std::shared_ptr<const Texture> makeTexture(TextureKind kind, std::mt19937_64& rng, int size = 256);


/// Material indices (into the scene being built) of one house's look. Every field is a
/// valid material index after makeHouseStyle().
struct HouseStyle {
  // Architecture.
  int floorWood = -1, floorTile = -1, floorCarpet = -1, floorMarble = -1;
  std::vector<int> wallPaints;  ///< several paint colours; rooms pick one each
  int bathroomWallTile = -1;
  int ceiling = -1;
  int door = -1, doorFrame = -1;
  int windowGlass = -1, windowFrame = -1;
  int stairs = -1, railing = -1;
  // Furniture and objects.
  int lightWood = -1, darkWood = -1;
  std::vector<int> fabrics;  ///< sofa / bed / cushion fabrics
  int metal = -1, ceramic = -1, mirror = -1, screen = -1, plant = -1, pot = -1, counterTop = -1;
  int bedding = -1, towel = -1, lamp = -1, brick = -1;
  std::vector<int> pictures;  ///< framed picture canvases
  // Added by the furniture code.
  std::vector<int> accents;  ///< flat accent colours (books, boxes, small objects)
  int paintedWood = -1;      ///< white / pale painted cabinetry (flat)
  int soil = -1;             ///< dark brown, plant pots' soil (flat)
};

/// Creates the textures and materials of one house in `mb`.
HouseStyle makeHouseStyle(std::mt19937_64& rng, MeshBuilder& mb);

}  // namespace justask::scene
