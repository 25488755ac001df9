#include "justask/scene/semantic_json.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"
#include "justask/scene/mpcat40.h"

namespace justask::scene {

using nlohmann::json;
using ordered = nlohmann::ordered_json;

namespace {

// Rounded to 0.1 mm so that the text is short and stable.
double r4(float v) { return std::round(double(v) * 10000.0) / 10000.0; }
ordered vec3(const Vec3f& v) { return ordered::array({r4(v.x()), r4(v.y()), r4(v.z())}); }

Vec3f readVec3(const json& j, const std::string& path, const std::string& where, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || !it->is_array() || it->size() != 3) {
    throw FormatError(path, where, std::string("key '") + key + "': expected [x, y, z]");
  }
  Vec3f v = Vec3f::Zero();
  float* out[3] = {&v.x(), &v.y(), &v.z()};
  for (size_t k = 0; k < 3; ++k) {
    if (!(*it)[k].is_number()) throw FormatError(path, where, std::string("key '") + key + "': expected numbers");
    *out[k] = (*it)[k].get<float>();
    if (!std::isfinite(*out[k])) throw FormatError(path, where, std::string("key '") + key + "': not a finite float");
  }
  return v;
}

}  // namespace

std::string semanticJson(const Scene& scene) {
  ordered j;
  j["scan"] = scene.name;
  j["levels"] = ordered::array();
  for (const auto& l : scene.levels) {
    j["levels"].push_back({{"index", l.index}, {"floor_z", r4(l.floorZ)}, {"ceiling_z", r4(l.ceilingZ)}});
  }
  j["rooms"] = ordered::array();
  for (const auto& r : scene.rooms) {
    ordered poly = ordered::array();
    for (const auto& p : r.polygon) poly.push_back({r4(p.x()), r4(p.y())});
    j["rooms"].push_back({{"index", r.index},
                          {"code", std::string(1, r.code)},
                          {"type", r.type},
                          {"level", r.level},
                          {"polygon", poly},
                          {"box", {{"min", vec3(r.box.min)}, {"max", vec3(r.box.max)}}}});
  }
  j["objects"] = ordered::array();
  for (const auto& o : scene.objects) {
    j["objects"].push_back({{"index", o.index},
                            {"room", o.room},
                            {"category", o.categoryName},
                            {"category_index", o.category},
                            {"center", vec3(o.center)},
                            {"axes", {vec3(o.axis0), vec3(o.axis1)}},
                            {"half_size", vec3(o.halfSize)}});
  }
  return j.dump(1) + "\n";
}

void readSemanticJson(const std::string& path, Scene& scene) {
  constexpr int64_t kMaxItems = 1 << 24;
  const json j = parseJson(readFile(path), path);
  if (!j.is_object()) throw FormatError(path, "top level", "expected an object");
  scene.levels.clear();
  scene.rooms.clear();
  scene.objects.clear();
  for (const char* key : {"levels", "rooms", "objects"}) {
    if (!j.contains(key) || !j[key].is_array()) {
      throw FormatError(path, "top level", std::string("key '") + key + "': expected an array");
    }
  }
  for (size_t i = 0; i < j["levels"].size(); ++i) {
    const json& l = j["levels"][i];
    const std::string where = "level " + std::to_string(i);
    if (!l.is_object() || !l.value("floor_z", json()).is_number() || !l.value("ceiling_z", json()).is_number()) {
      throw FormatError(path, where, "expected {index, floor_z, ceiling_z}");
    }
    scene.levels.push_back({intKeyIn(l, "index", int(i), 0, kMaxItems, path, where), l["floor_z"].get<float>(),
                            l["ceiling_z"].get<float>()});
  }
  for (size_t i = 0; i < j["rooms"].size(); ++i) {
    const json& r = j["rooms"][i];
    const std::string where = "room " + std::to_string(i);
    if (!r.is_object()) throw FormatError(path, where, "expected an object");
    Room room;
    room.index = intKeyIn(r, "index", int(i), 0, kMaxItems, path, where);
    const std::string code = stringKey(r, "code", "-", path, where);
    if (code.size() != 1) throw FormatError(path, where, "key 'code': expected one character, got '" + code + "'");
    room.code = code[0];
    room.type = stringKey(r, "type", regionTypeName(room.code), path, where);
    room.level = intKeyIn(r, "level", 0, 0, std::max<int64_t>(0, int64_t(scene.levels.size()) - 1), path, where);
    if (r.contains("polygon")) {
      if (!r["polygon"].is_array()) throw FormatError(path, where, "key 'polygon': expected [[x, y], ...]");
      for (const auto& p : r["polygon"]) {
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
          throw FormatError(path, where, "key 'polygon': expected [[x, y], ...]");
        }
        room.polygon.push_back({p[0].get<float>(), p[1].get<float>()});
      }
    }
    if (!r.contains("box") || !r["box"].is_object()) throw FormatError(path, where, "missing key 'box'");
    room.box.min = readVec3(r["box"], path, where, "min");
    room.box.max = readVec3(r["box"], path, where, "max");
    scene.rooms.push_back(std::move(room));
  }
  for (size_t i = 0; i < j["objects"].size(); ++i) {
    const json& o = j["objects"][i];
    const std::string where = "object " + std::to_string(i);
    if (!o.is_object()) throw FormatError(path, where, "expected an object");
    SceneObject obj;
    obj.index = intKeyIn(o, "index", int(i), 0, kMaxItems, path, where);
    obj.room = intKeyIn(o, "room", -1, -1, int64_t(scene.rooms.size()) - 1, path, where);
    obj.categoryName = stringKey(o, "category", "", path, where);
    obj.category = intKeyIn(o, "category_index", mpcat40Index(obj.categoryName), 0, kMpcat40Count - 1, path, where);
    if (obj.category < 0 || obj.category >= kMpcat40Count) {
      throw FormatError(path, where, "unknown mpcat40 category '" + obj.categoryName + "'");
    }
    if (obj.categoryName.empty()) obj.categoryName = mpcat40()[size_t(obj.category)].name;
    obj.center = readVec3(o, path, where, "center");
    obj.halfSize = readVec3(o, path, where, "half_size");
    if (!o.contains("axes") || !o["axes"].is_array() || o["axes"].size() != 2) {
      throw FormatError(path, where, "key 'axes': expected two [x, y, z] axes");
    }
    json axes = {{"a", o["axes"][0]}, {"b", o["axes"][1]}};
    obj.axis0 = readVec3(axes, path, where, "a");
    obj.axis1 = readVec3(axes, path, where, "b");
    scene.objects.push_back(std::move(obj));
  }
}

}  // namespace justask::scene
