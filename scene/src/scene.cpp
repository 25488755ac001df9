#include "justask/scene/scene.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "justask/core/error.h"

namespace justask::scene {

void Bounds::extend(const Vec3f& p) {
  min = min.cwiseMin(p);
  max = max.cwiseMax(p);
}

namespace {
bool finite(const Vec3f& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }
}  // namespace

void Scene::finalize() {
  const std::string src = source.empty() ? name : source;
  const size_t nv = positions.size();
  if (indices.empty()) throw FormatError(src, "", "mesh has no faces");
  if (indices.size() % 3 != 0) throw FormatError(src, "", "index count is not a multiple of 3");
  if (!uvs.empty() && uvs.size() != nv) throw FormatError(src, "", "UV count differs from vertex count");
  if (!colors.empty() && colors.size() != nv) throw FormatError(src, "", "colour count differs from vertex count");
  for (size_t i = 0; i < nv; ++i) {
    if (!finite(positions[i])) {
      throw FormatError(src, "vertex " + std::to_string(i), "non-finite position");
    }
  }
  for (size_t k = 0; k < indices.size(); ++k) {
    if (indices[k] >= nv) {
      throw FormatError(src, "triangle " + std::to_string(k / 3),
                        "vertex index " + std::to_string(indices[k]) + " out of range");
    }
  }
  const size_t nt = triangleCount();
  if (materials.empty()) materials.push_back(Material{"default", {0.8f, 0.8f, 0.8f}, -1});
  if (triangleMaterial.empty()) triangleMaterial.assign(nt, 0);
  if (triangleSemantics.empty()) triangleSemantics.assign(nt, SemanticIds{});
  if (triangleMaterial.size() != nt || triangleSemantics.size() != nt) {
    throw FormatError(src, "", "per-triangle material / semantic arrays do not match the triangle count");
  }
  for (size_t t = 0; t < nt; ++t) {
    if (triangleMaterial[t] < 0 || size_t(triangleMaterial[t]) >= materials.size()) {
      throw FormatError(src, "triangle " + std::to_string(t), "material index out of range");
    }
  }
  for (const auto& m : materials) {
    if (m.texture >= 0 && size_t(m.texture) >= textures.size()) {
      throw FormatError(src, "material '" + m.name + "'", "texture index out of range");
    }
  }
  // Area-weighted vertex normals where the input has none (or invalid ones).
  if (normals.size() != nv) {
    normals.assign(nv, Vec3f{0, 0, 0});
    for (size_t t = 0; t < nt; ++t) {
      const Vec3f& a = positions[indices[3 * t]];
      const Vec3f& b = positions[indices[3 * t + 1]];
      const Vec3f& c = positions[indices[3 * t + 2]];
      const Vec3f n = (b - a).cross(c - a);
      for (int k = 0; k < 3; ++k) normals[indices[3 * t + size_t(k)]] += n;
    }
    for (auto& n : normals) n = normalizedOr(n, Vec3f{0, 0, 1});
  }
  bounds = Bounds{};
  for (const auto& p : positions) bounds.extend(p);
}

Vec3f meanColor(const Texture& t) {
  double sum[3] = {0, 0, 0};
  const size_t n = size_t(t.width) * size_t(t.height);
  for (size_t i = 0; i < n && 3 * i + 2 < t.rgb.size(); ++i) {
    for (int c = 0; c < 3; ++c) sum[c] += t.rgb[3 * i + size_t(c)];
  }
  if (n == 0) return {0.8f, 0.8f, 0.8f};
  return {float(sum[0] / (255.0 * double(n))), float(sum[1] / (255.0 * double(n))), float(sum[2] / (255.0 * double(n)))};
}

std::string semanticMeshName(const SemanticIds& ids) {
  return "sem_c" + std::to_string(ids.category) + "_i" + std::to_string(ids.instance) + "_r" +
         std::to_string(ids.room);
}

bool parseSemanticMeshName(const std::string& name, SemanticIds& ids) {
  int c = 0, i = 0, r = 0, used = 0;
  if (std::sscanf(name.c_str(), "sem_c%d_i%d_r%d%n", &c, &i, &r, &used) != 3) return false;
  if (size_t(used) != name.size() && name[size_t(used)] != '_') return false;
  ids = {c, i, r};
  return true;
}

}  // namespace justask::scene
