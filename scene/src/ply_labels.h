#pragma once
// A small reader of a PLY file's header and face list, for the per-face properties that
// assimp drops: Matterport `house_segmentations/<scan>.ply` and `region_segmentations`
// meshes carry `material_id`, `segment_id` and `category_id` on every face.
// Formats: ascii, binary_little_endian and binary_big_endian, any vertex property layout
// (vertex data is skipped), any scalar type for the label properties.

#include <cstdint>
#include <string>
#include <vector>

namespace justask::scene::detail {

/// The per-face labels of a PLY file, in face order. A label vector is empty when the
/// file's face element has no property of that name.
struct PlyFaceLabels {
  size_t vertexCount = 0;
  size_t faceCount = 0;
  std::vector<uint32_t> faceVertexCounts;  ///< vertices of each face (3 for a triangle)
  std::vector<int> materialId;
  std::vector<int> segmentId;
  std::vector<int> categoryId;

  /// True when at least one of the three label properties is present.
  bool hasLabels() const { return !materialId.empty() || !segmentId.empty() || !categoryId.empty(); }
  /// Triangles the faces give when each n-gon (n >= 3) is split into n - 2 triangles.
  size_t triangleCount() const;
};

/// Reads the header and the face list of a PLY file (the label vectors stay empty without
/// label properties). It also validates what assimp would trust, so the mesh loader runs it
/// first: element counts that the file's size can hold, faces of 3 to 1024 vertices, vertex
/// indices in range. Throws IoError when the file cannot be read and FormatError (naming the
/// file and the header line or face) when it is malformed.
PlyFaceLabels readPlyFaceLabels(const std::string& path);

}  // namespace justask::scene::detail
