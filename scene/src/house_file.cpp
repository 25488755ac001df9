#include "justask/scene/house_file.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/scene/mpcat40.h"

namespace justask::scene {

namespace {

/// The tokens of one record and where it came from, for messages.
struct Record {
  const std::string& path;
  int line;
  std::vector<std::string> tokens;

  std::string where() const { return "line " + std::to_string(line); }

  [[noreturn]] void fail(const std::string& what) const { throw FormatError(path, where(), what); }

  void need(size_t fields, const char* layout) const {
    if (tokens.size() < fields + 1) {
      fail(tokens[0] + " record needs " + std::to_string(fields) + " fields (" + layout + "), got " +
           std::to_string(tokens.size() - 1));
    }
  }

  int integer(size_t i, const char* name) const {
    const std::string& t = tokens[i];
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(t.c_str(), &end, 10);
    if (end == t.c_str() || *end != '\0' || errno == ERANGE || v < -2147483647L || v > 2147483647L) {
      fail(tokens[0] + " record: field '" + name + "' is not an integer: '" + t + "'");
    }
    return int(v);
  }

  float number(size_t i, const char* name) const {
    const std::string& t = tokens[i];
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0' || !std::isfinite(v)) {
      fail(tokens[0] + " record: field '" + name + "' is not a number: '" + t + "'");
    }
    return float(v);
  }

  Vec3f vec3(size_t i, const char* name) const {
    return {number(i, name), number(i + 1, name), number(i + 2, name)};
  }

  void checkIndex(int index, size_t expected, const char* what) const {
    if (index < 0 || size_t(index) != expected) {
      fail(std::string(what) + " index " + std::to_string(index) + " is out of order (expected " +
           std::to_string(expected) + ")");
    }
  }
};

constexpr const char* kLevelLayout = "L level_index #regions label px py pz xlo ylo zlo xhi yhi zhi";
constexpr const char* kRegionLayout = "R region_index level_index 0 0 label px py pz xlo ylo zlo xhi yhi zhi";
constexpr const char* kCategoryLayout =
    "C category_index category_mapping_index category_mapping_name mpcat40_index mpcat40_name";
constexpr const char* kSurfaceLayout = "S surface_index region_index 0 label ...";
constexpr const char* kVertexLayout = "V vertex_index surface_index label px py pz ...";
constexpr const char* kObjectLayout =
    "O object_index region_index category_index px py pz a0x a0y a0z a1x a1y a1z r0 r1 r2";

}  // namespace

int HouseFile::mpcat40OfMappingIndex(int mappingIndex) const {
  if (mappingIndex <= 0) return 0;
  for (const auto& c : categories) {
    if (c.mappingIndex == mappingIndex) return c.mpcat40;
  }
  return kMpcat40Count - 1;  // 41, unlabeled
}

HouseFile parseHouseFile(const std::string& path) {
  requireRegularFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open for reading: " + std::strerror(errno));

  HouseFile house;
  // O records name their category by category_index; resolved after all C records are read.
  struct PendingObject {
    int line;
    int categoryIndex;
  };
  std::vector<PendingObject> pending;
  std::unordered_map<int, size_t> categoryByIndex;
  // S surfaces (a region's floor outline) and the V vertices on them, in file order.
  struct Surface {
    int region;
    std::vector<Vec2f> outline;
  };
  std::unordered_map<int, Surface> surfaces;
  std::vector<int> surfaceOrder;
  struct PendingVertex {
    int line;
    int surface;
    Vec2f xy;
  };
  std::vector<PendingVertex> vertices;

  std::string line;
  int lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (lineNo == 1) {
      std::string header = line;
      while (!header.empty() && (header.back() == ' ' || header.back() == '\t')) header.pop_back();
      if (header != "ASCII 1.1") {
        throw FormatError(path, "line 1", "expected the header 'ASCII 1.1', got '" + line + "'");
      }
      continue;
    }
    Record r{path, lineNo, {}};
    std::istringstream ls(line);
    for (std::string t; ls >> t;) r.tokens.push_back(std::move(t));
    if (r.tokens.empty()) continue;
    const std::string& type = r.tokens[0];
    if (type == "L") {
      r.need(12, kLevelLayout);
      Level l;
      l.index = r.integer(1, "level_index");
      r.checkIndex(l.index, house.levels.size(), "level");
      l.floorZ = r.number(9, "zlo");
      l.ceilingZ = r.number(12, "zhi");
      house.levels.push_back(l);
    } else if (type == "R") {
      r.need(14, kRegionLayout);
      Room room;
      room.index = r.integer(1, "region_index");
      r.checkIndex(room.index, house.rooms.size(), "region");
      room.level = r.integer(2, "level_index");
      const std::string& label = r.tokens[5];
      if (label.size() != 1) r.fail("R record: region label '" + label + "' is not a single character");
      room.code = label[0];
      room.type = regionTypeName(room.code);
      room.box.min = r.vec3(9, "xlo ylo zlo");
      room.box.max = r.vec3(12, "xhi yhi zhi");
      house.rooms.push_back(std::move(room));
    } else if (type == "C") {
      r.need(5, kCategoryLayout);
      HouseCategory c;
      c.index = r.integer(1, "category_index");
      c.mappingIndex = r.integer(2, "category_mapping_index");
      c.mappingName = r.tokens[3];
      for (char& ch : c.mappingName) {
        if (ch == '#') ch = ' ';
      }
      c.mpcat40 = r.integer(4, "mpcat40_index");
      if (c.mpcat40 < 0 || c.mpcat40 >= kMpcat40Count) {
        r.fail("C record: mpcat40_index " + std::to_string(c.mpcat40) + " is out of range 0.." +
               std::to_string(kMpcat40Count - 1));
      }
      c.mpcat40Name = mpcat40()[size_t(c.mpcat40)].name;
      if (!categoryByIndex.emplace(c.index, house.categories.size()).second) {
        r.fail("C record: category_index " + std::to_string(c.index) + " appears twice");
      }
      house.categories.push_back(std::move(c));
    } else if (type == "O") {
      r.need(15, kObjectLayout);
      SceneObject o;
      o.index = r.integer(1, "object_index");
      r.checkIndex(o.index, house.objects.size(), "object");
      o.room = r.integer(2, "region_index");
      if (o.room < -1) r.fail("O record: region_index " + std::to_string(o.room) + " is negative");
      pending.push_back({lineNo, r.integer(3, "category_index")});
      o.center = r.vec3(4, "px py pz");
      o.axis0 = r.vec3(7, "a0x a0y a0z");
      o.axis1 = r.vec3(10, "a1x a1y a1z");
      o.halfSize = r.vec3(13, "r0 r1 r2");
      house.objects.push_back(std::move(o));
    } else if (type == "S") {
      r.need(4, kSurfaceLayout);
      const int index = r.integer(1, "surface_index");
      if (!surfaces.emplace(index, Surface{r.integer(2, "region_index"), {}}).second) {
        r.fail("S record: surface_index " + std::to_string(index) + " appears twice");
      }
      surfaceOrder.push_back(index);
    } else if (type == "V") {
      r.need(6, kVertexLayout);
      const Vec3f p = r.vec3(4, "px py pz");
      vertices.push_back({lineNo, r.integer(2, "surface_index"), {p.x(), p.y()}});
    } else if (type == "H" || type == "P" || type == "I" || type == "E") {
      // Not used by justask.
    } else {
      r.fail("unknown record type '" + type + "' (expected H, L, R, P, S, V, I, C, O or E)");
    }
  }
  if (in.bad()) throw IoError(path + ": read failed");
  if (lineNo == 0) throw FormatError(path, "line 1", "empty file (expected the header 'ASCII 1.1')");

  for (size_t i = 0; i < house.objects.size(); ++i) {
    SceneObject& o = house.objects[i];
    const PendingObject& p = pending[i];
    const std::string where = "line " + std::to_string(p.line);
    if (o.room >= 0 && size_t(o.room) >= house.rooms.size()) {
      throw FormatError(path, where, "O record: region_index " + std::to_string(o.room) + " names no R record (" +
                                         std::to_string(house.rooms.size()) + " regions)");
    }
    if (p.categoryIndex < 0) {
      o.category = 0;  // no category: void
    } else {
      auto it = categoryByIndex.find(p.categoryIndex);
      if (it == categoryByIndex.end()) {
        throw FormatError(path, where,
                          "O record: category_index " + std::to_string(p.categoryIndex) + " names no C record");
      }
      o.category = house.categories[it->second].mpcat40;
    }
    o.categoryName = mpcat40()[size_t(o.category)].name;
  }

  // Room outlines: the vertices of each region's first surface (its floor), counter-clockwise.
  for (const PendingVertex& v : vertices) {
    auto it = surfaces.find(v.surface);
    if (it == surfaces.end()) {
      throw FormatError(path, "line " + std::to_string(v.line),
                        "V record: surface_index " + std::to_string(v.surface) + " names no S record");
    }
    it->second.outline.push_back(v.xy);
  }
  for (int index : surfaceOrder) {
    const Surface& surface = surfaces[index];
    if (surface.region < 0 || size_t(surface.region) >= house.rooms.size() || surface.outline.size() < 3) continue;
    Room& room = house.rooms[size_t(surface.region)];
    if (!room.polygon.empty()) continue;
    room.polygon = surface.outline;
    double area2 = 0;
    for (size_t i = 0; i < room.polygon.size(); ++i) {
      const Vec2f& a = room.polygon[i];
      const Vec2f& b = room.polygon[(i + 1) % room.polygon.size()];
      area2 += double(a.x()) * b.y() - double(b.x()) * a.y();
    }
    if (area2 < 0) std::reverse(room.polygon.begin(), room.polygon.end());
  }
  return house;
}

void readHouseFile(const std::string& path, Scene& scene) {
  HouseFile house = parseHouseFile(path);
  scene.levels = std::move(house.levels);
  scene.rooms = std::move(house.rooms);
  scene.objects = std::move(house.objects);
}

}  // namespace justask::scene
