#pragma once
// `<scan>_semantic.json`: the room and object metadata of a scene (what a Matterport
// `.house` file holds), written by the procedural houses and read back with their meshes.
//
// {"scan": S, "levels": [{"index", "floor_z", "ceiling_z"}],
//  "rooms": [{"index", "code", "type", "level", "polygon": [[x, y], ...],
//             "box": {"min": [x, y, z], "max": [x, y, z]}}],
//  "objects": [{"index", "room", "category", "category_index", "center": [x, y, z],
//               "axes": [[x, y, z], [x, y, z]], "half_size": [a, b, c]}]}

#include <string>

#include "justask/scene/scene.h"

namespace justask::scene {

/// The semantic sidecar text of a scene's levels, rooms and objects (stable key order and
/// number formatting, so that the same scene gives the same bytes).
std::string semanticJson(const Scene& scene);
/// Reads a sidecar into `scene.levels`, `scene.rooms` and `scene.objects`.
/// Throws FormatError naming the file and the entry.
void readSemanticJson(const std::string& path, Scene& scene);

}  // namespace justask::scene
