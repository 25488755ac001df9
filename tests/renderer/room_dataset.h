#pragma once
// A 4 x 3 x 2.6 m room with two viewpoints (vpa at x = 1, vpb at x = 3; camera 1.5 m up),
// written as a dataset folder: DIR/scans/room/room.glb and DIR/connectivity/ (scans.txt and
// room_connectivity.json). Shared by the render command's tests and the library's.

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "justask/scene/mesh_builder.h"
#include "justask/scene/scene_export.h"

namespace justask::testing {

inline void writeRoomDataset(const std::string& dir) {
  scene::Scene sc;
  sc.name = "room";
  scene::MeshBuilder mb(sc);
  scene::Material a, b;
  a.diffuse = {0.7f, 0.6f, 0.5f};
  b.diffuse = {0.3f, 0.5f, 0.8f};
  const int ma = mb.addMaterial(a), mbm = mb.addMaterial(b);
  mb.addQuad({0, 0, 0}, {4, 0, 0}, {4, 3, 0}, {0, 3, 0}, ma, scene::SemanticIds{2, 0, 0});
  mb.addQuad({0, 0, 2.6f}, {0, 3, 2.6f}, {4, 3, 2.6f}, {4, 0, 2.6f}, mbm, scene::SemanticIds{17, 1, 0});
  mb.addQuad({0, 0, 0}, {0, 3, 0}, {0, 3, 2.6f}, {0, 0, 2.6f}, mbm, scene::SemanticIds{1, 2, 0});
  mb.addQuad({4, 0, 0}, {4, 0, 2.6f}, {4, 3, 2.6f}, {4, 3, 0}, ma, scene::SemanticIds{1, 3, 0});
  mb.addQuad({0, 0, 0}, {0, 0, 2.6f}, {4, 0, 2.6f}, {4, 0, 0}, mbm, scene::SemanticIds{1, 4, 0});
  mb.addQuad({0, 3, 0}, {4, 3, 0}, {4, 3, 2.6f}, {0, 3, 2.6f}, ma, scene::SemanticIds{1, 5, 0});
  mb.addBox(2.0f, 2.2f, 0.0f, 0.3f, 0.3f, 0.8f, 0.0f, ma, scene::SemanticIds{5, 6, 0});
  sc.finalize();
  std::filesystem::create_directories(dir + "/scans/room");
  scene::writeGlb(sc, dir + "/scans/room/room.glb");
  nlohmann::json arr = nlohmann::json::array();
  const char* ids[2] = {"vpa", "vpb"};
  const double xs[2] = {1.0, 3.0};
  for (int i = 0; i < 2; ++i) {
    arr.push_back({{"image_id", ids[i]},
                   {"pose", {1, 0, 0, xs[i], 0, 1, 0, 1.0, 0, 0, 1, 1.5, 0, 0, 0, 1}},
                   {"included", true},
                   {"height", 1.5},
                   {"visible", {i == 1, i == 0}},
                   {"unobstructed", {i == 1, i == 0}}});
  }
  std::filesystem::create_directories(dir + "/connectivity");
  std::ofstream(dir + "/connectivity/room_connectivity.json") << arr.dump();
  std::ofstream(dir + "/connectivity/scans.txt") << "room\n";
}

}  // namespace justask::testing
