#pragma once
// Writes a Scene in the formats of a Matterport scan: GLB with embedded textures, OBJ + MTL
// with PNG textures beside it, and the `_semantic.json` sidecar. Coordinates are written as
// they are (z-up, metres, no axis conversion). Semantic ids travel in the mesh / group names:
// one mesh (GLB) or group (OBJ) per (material, SemanticIds) named
// `semanticMeshName(ids) + "_m" + <material index>`. Every file is written atomically, and the
// same scene gives byte-identical files.

#include <string>

#include "justask/scene/scene.h"

namespace justask::scene {

/// GLB (glTF 2.0 binary, written directly: assimp 5.2's exporter takes seconds per house):
/// a root node named after the scene with one child node per mesh (named like it), one
/// primitive per mesh (float positions with min / max, normals, TEXCOORD_0 with v flipped to
/// glTF's top-left origin, COLOR_0 when the scene has colours, uint16 / uint32 indices),
/// materials with baseColorFactor (white where a texture is present, so that it is not
/// tinted; else the diffuse colour), baseColorTexture, and `extras.diffuse` (the material's
/// diffuse colour, the texture's mean for textured ones), every texture embedded as PNG with
/// a repeating sampler. Throws IoError on failure.
void writeGlb(const Scene& scene, const std::string& path);

/// OBJ + MTL (`<objPath minus .obj>.mtl`) and the textures as `textures/<name>.png` beside
/// them: `g` groups with `usemtl`, shared `v` / `vt` / `vn` lists (positions 0.1 mm, normals
/// 1e-4, UVs 1e-5), `Kd` = the material's diffuse colour, `map_Kd` the texture.
void writeObj(const Scene& scene, const std::string& objPath);

/// `<dir>/<scene.name>/`: `<scan>.glb`, `<scan>.obj`, `<scan>.mtl`, `textures/*.png` and
/// `<scan>_semantic.json`. Throws InvalidArgument when the scene has no usable name.
void writeScanFolder(const Scene& scene, const std::string& dir);

}  // namespace justask::scene
