#pragma once
// The immutable Scene: triangles with positions, normals, UVs and colours, materials,
// textures decoded once and shared, per-triangle semantic ids, room / object metadata.
// Frame: z-up, metres (the Matterport3D world frame).

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "justask/scene/geometry.h"

namespace justask::scene {

/// Axis-aligned box, metres.
struct Bounds {
  Vec3f min{1e30f, 1e30f, 1e30f};
  Vec3f max{-1e30f, -1e30f, -1e30f};
  bool empty() const { return min.x() > max.x(); }
  void extend(const Vec3f& p);
};

/// A decoded texture image, 8-bit RGB, rows top to bottom.
struct Texture {
  std::string name;  ///< file name or embedded name
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  ///< width * height * 3
};

/// Mean colour of a texture, linear RGB in [0, 1] (0.8 grey for an empty texture).
Vec3f meanColor(const Texture& t);

struct Material {
  std::string name;
  Vec3f diffuse{0.8f, 0.8f, 0.8f};  ///< linear RGB in [0, 1], used when there is no texture
  int texture = -1;                 ///< index into Scene::textures, -1 = flat colour
};

/// Semantic labels of one triangle. -1 = unknown.
struct SemanticIds {
  int category = 0;   ///< mpcat40 index (0 = void)
  int instance = -1;  ///< object instance (index into Scene::objects when known)
  int room = -1;      ///< region (index into Scene::rooms when known)
  bool operator==(const SemanticIds& o) const {
    return category == o.category && instance == o.instance && room == o.room;
  }
};

/// A floor level of a house.
struct Level {
  int index = 0;
  float floorZ = 0;    ///< metres
  float ceilingZ = 0;  ///< metres
};

/// A room (Matterport region).
struct Room {
  int index = 0;
  char code = '-';             ///< Matterport region label code, e.g. 'b' bedroom
  std::string type;            ///< readable type, e.g. "bedroom"
  int level = 0;
  std::vector<Vec2f> polygon;  ///< floor outline, counter-clockwise, metres (may be empty)
  Bounds box;                  ///< floor to ceiling
};

/// An object (Matterport object record): an oriented box.
struct SceneObject {
  int index = 0;
  int room = -1;        ///< index into rooms, -1 unknown
  int category = 0;     ///< mpcat40 index
  std::string categoryName;  ///< mpcat40 name
  Vec3f center = Vec3f::Zero();    ///< metres
  Vec3f axis0{1, 0, 0}, axis1{0, 1, 0};  ///< unit box axes (the third is their cross product)
  Vec3f halfSize = Vec3f::Zero();  ///< half extents along axis0, axis1, axis0 x axis1
};

/// A triangle mesh scene. Built by loaders and generators, then shared as
/// std::shared_ptr<const Scene>.
struct Scene {
  std::string name;    ///< scan id
  std::string source;  ///< file it came from (for messages)
  // Per vertex. uvs and colors are empty or one per vertex.
  std::vector<Vec3f> positions;
  std::vector<Vec3f> normals;
  std::vector<Vec2f> uvs;
  std::vector<Vec3f> colors;  ///< linear RGB in [0, 1]
  // Per triangle.
  std::vector<uint32_t> indices;  ///< 3 per triangle
  std::vector<int> triangleMaterial;
  std::vector<SemanticIds> triangleSemantics;
  std::vector<Material> materials;
  std::vector<std::shared_ptr<const Texture>> textures;
  std::vector<Level> levels;
  std::vector<Room> rooms;
  std::vector<SceneObject> objects;
  Bounds bounds;

  size_t triangleCount() const { return indices.size() / 3; }
  /// Checks sizes, indices and finiteness (FormatError naming `source`), computes bounds and
  /// missing normals, fills missing per-triangle material / semantic entries with defaults.
  void finalize();
};

/// Mesh name that carries a triangle group's semantic ids through formats without
/// per-face attributes (GLB / OBJ): "sem_c<category>_i<instance>_r<room>" (+ optional
/// "_<anything>" suffix).
std::string semanticMeshName(const SemanticIds& ids);
/// Parses semanticMeshName(); false when `name` does not carry semantic ids.
bool parseSemanticMeshName(const std::string& name, SemanticIds& ids);

}  // namespace justask::scene
