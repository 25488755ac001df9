#pragma once
// Loading mesh files into a Scene (through assimp): OBJ + MTL with texture files, PLY with
// per-vertex colours and Matterport's per-face labels, GLB / glTF with embedded textures.
//
// What loadScene gives:
// - Every mesh of every node, flattened with the node transforms (instanced meshes once per
//   node); polygons triangulated; a mirroring transform flips the winding back. Frame: the
//   file's own (Matterport meshes are z-up metres); with LoadOptions::yUp a y-up file is turned
//   z-up by (x, y, z) -> (x, -z, y) after the node transforms (positions and normals).
// - One Material per assimp material, in assimp's order: name, diffuse (or glTF base) colour,
//   and its diffuse / base-colour texture. Each distinct texture (file path, or embedded image)
//   is decoded once (OpenCV, to 8-bit RGB) and shared by every material that names it.
// - UVs as assimp gives them: OpenGL convention, v = 0 at the BOTTOM of the image, so a texel
//   is read at row (1 - v) * height of Texture::rgb (stored top row first). uvs are empty when
//   no mesh has texture coordinates, else (0, 0) for meshes without.
// - colors: empty when no mesh has vertex colours, else RGB in [0, 1] (alpha dropped), and
//   white (1, 1, 1) for the vertices of meshes without.
// - Per-triangle SemanticIds from the mesh name (semanticMeshName / parseSemanticMeshName),
//   else the mesh name less assimp's "-<k>" primitive suffix, else the node's name or the
//   nearest ancestor's; default SemanticIds{} when none carries ids. Note: assimp's glTF
//   exporter merges the meshes of one node into one glTF mesh, whose primitives come back named
//   "<first mesh name>-<k>"; write one node per semantic mesh (named like it) to keep the ids.
// - PLY files whose faces carry `material_id` / `segment_id` / `category_id` (Matterport
//   house_segmentations and region_segmentations): per triangle SemanticIds{category, instance =
//   segment_id, room}. With a .house file, category = the mpcat40 index of the C record whose
//   category_mapping_index is the face's category_id (HouseFile::mpcat40OfMappingIndex) and
//   room = the region of object `segment_id` when that object exists (else -1). WITHOUT a
//   .house file, category keeps the RAW category_id (a category_mapping.tsv row, not an mpcat40
//   index; -1 where unlabeled) and room = -1.
// - Sidecars: the .house file (options.houseFile, or `<dir>/<stem>.house` when it exists) fills
//   levels, rooms and objects; then the semantic JSON (options.semanticJson, or
//   `<dir>/<stem>_semantic.json` when it exists) replaces them when present.
// - Scene::name = the file's stem, Scene::source = the path; finalize() has run.
//
// Errors: a missing file -> IoError naming it; an unsupported extension -> FormatError naming
// the file and the supported ones; a file assimp cannot read -> FormatError with assimp's
// message; no faces, NaN / infinite vertices -> FormatError naming the file. A texture file
// that is missing (or cannot be decoded) prints one warning line to stderr naming the texture
// and the mesh file, and its materials use their flat diffuse colour.

#include <memory>
#include <string>
#include <vector>

#include "justask/scene/scene.h"

namespace justask::scene {

/// How loadScene reads a mesh file.
struct LoadOptions {
  /// Convert a y-up input (habitat-style GLB: x right, y up, -z forward) to z-up:
  /// (x, y, z)_zup = (x, -z, y).
  bool yUp = false;
  /// Semantic sidecar (semantic_json.h); "" = `<dir>/<stem>_semantic.json` when it exists.
  std::string semanticJson;
  /// Matterport .house file (house_file.h); "" = `<dir>/<stem>.house` when it exists.
  std::string houseFile;
};

/// The mesh file extensions loadScene reads, lower case with the dot: .obj .ply .glb .gltf.
const std::vector<std::string>& supportedMeshExtensions();

/// Loads a mesh file (and its sidecars) into an immutable Scene; see the file comment for
/// the conventions and errors.
std::shared_ptr<const Scene> loadScene(const std::string& path, const LoadOptions& options = {});

}  // namespace justask::scene
