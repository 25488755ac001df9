// `justask scene ...`: procedural houses (`scene generate`) and mesh statistics (`scene info`).

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "justask/core/error.h"
#include "justask/core/timer.h"
#include "justask/scene/mesh_io.h"
#include "justask/scene/mpcat40.h"
#include "justask/scene/procedural_house.h"
#include "justask/scene/scene_export.h"

namespace justask::app {

namespace {

/// "name count, name count, ..." in name order.
std::string countList(const std::map<std::string, int>& counts) {
  std::string s;
  for (const auto& [name, n] : counts) s += (s.empty() ? "" : ", ") + name + " " + std::to_string(n);
  return s;
}

/// Rooms by type, levels, triangles, objects, categories and size of a scene.
void printSceneStats(const scene::Scene& s) {
  std::map<std::string, int> rooms;
  for (const auto& r : s.rooms) ++rooms[r.type.empty() ? std::string(1, r.code) : r.type];
  std::map<int, size_t> perCategory;
  for (const auto& t : s.triangleSemantics) ++perCategory[t.category];
  std::map<std::string, int> objects;
  for (const auto& o : s.objects) ++objects[o.categoryName.empty() ? std::to_string(o.category) : o.categoryName];
  std::string categories;
  for (const auto& [c, n] : perCategory) {
    const std::string name = c >= 0 && c < scene::kMpcat40Count ? scene::mpcat40()[size_t(c)].name : std::to_string(c);
    categories += (categories.empty() ? "" : ", ") + name;
  }
  const auto& b = s.bounds;
  std::printf("scan        %s\n", s.name.c_str());
  std::printf("rooms       %zu%s%s\n", s.rooms.size(), rooms.empty() ? "" : ": ", countList(rooms).c_str());
  std::printf("levels      %zu\n", s.levels.size());
  for (const auto& l : s.levels) {
    std::printf("  level %d   floor %.2f m, ceiling %.2f m\n", l.index, double(l.floorZ), double(l.ceilingZ));
  }
  std::printf("triangles   %zu (%zu vertices, %zu materials, %zu textures)\n", s.triangleCount(), s.positions.size(),
              s.materials.size(), s.textures.size());
  std::printf("objects     %zu%s%s\n", s.objects.size(), objects.empty() ? "" : ": ", countList(objects).c_str());
  std::printf("categories  %zu: %s\n", perCategory.size(), categories.c_str());
  if (!b.empty()) {
    std::printf("size        %.2f x %.2f x %.2f m\n", double(b.max.x() - b.min.x()), double(b.max.y() - b.min.y()),
                double(b.max.z() - b.min.z()));
  }
}

}  // namespace

void addSceneCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("scene", "Procedural houses and mesh statistics");
  cmd->require_subcommand(1);

  auto* gen = cmd->add_subcommand("generate", "Generate a procedural house and write it like a Matterport scan");
  auto opts = std::make_shared<scene::HouseOptions>();
  auto out = std::make_shared<std::string>();
  gen->add_option("--seed", opts->seed, "House seed (the same seed gives the same files)")->capture_default_str();
  gen->add_option("--out", *out, "Folder to write <scan>/<scan>.glb, .obj, .mtl, textures, _semantic.json")->required();
  gen->add_option("--scan", opts->scan, "Scan id (default house<seed>)");
  gen->add_option("--rooms-min", opts->minRooms, "Fewest rooms (hallways and stairs included)")->capture_default_str();
  gen->add_option("--rooms-max", opts->maxRooms, "Most rooms")->capture_default_str();
  gen->add_option("--two-floor-share", opts->twoFloorShare, "Probability of a two-floor house")->capture_default_str();
  gen->callback([=] {
    Stopwatch clock;
    const auto house = scene::generateHouse(*opts);
    const double generated = clock.seconds();
    scene::writeScanFolder(*house, *out);
    const double total = clock.seconds();
    printSceneStats(*house);
    std::printf("wrote       %s/%s\n", out->c_str(), house->name.c_str());
    std::printf("time        %.3f s (generate %.3f s, write %.3f s)\n", total, generated, total - generated);
  });

  auto* info = cmd->add_subcommand("info", "Statistics of a mesh file (OBJ, PLY, GLB / glTF) and its sidecars");
  auto mesh = std::make_shared<std::string>();
  auto yUp = std::make_shared<bool>(false);
  info->add_option("--mesh", *mesh, "Mesh file")->required();
  info->add_flag("--y-up", *yUp, "The file is y-up (habitat-style GLB): convert to z-up");
  info->callback([=] {
    Stopwatch clock;
    scene::LoadOptions lo;
    lo.yUp = *yUp;
    const auto s = scene::loadScene(*mesh, lo);
    const double loaded = clock.seconds();
    printSceneStats(*s);
    std::printf("time        %.3f s (load)\n", loaded);
  });
}

}  // namespace justask::app
