#include "justask/scene/scene_export.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <unordered_map>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/scene/semantic_json.h"

namespace justask::scene {

namespace {

/// Triangles of one (material, semantic ids) pair, in scene order.
struct Group {
  int material = 0;
  SemanticIds ids;
  std::vector<uint32_t> triangles;
  std::string name;
};

std::vector<Group> groupTriangles(const Scene& s) {
  std::vector<Group> groups;
  std::map<std::tuple<int, int, int, int>, size_t> index;
  const size_t nt = s.triangleCount();
  for (size_t t = 0; t < nt; ++t) {
    const int m = t < s.triangleMaterial.size() ? std::max(0, s.triangleMaterial[t]) : 0;
    const SemanticIds ids = t < s.triangleSemantics.size() ? s.triangleSemantics[t] : SemanticIds{};
    const auto key = std::make_tuple(m, ids.category, ids.instance, ids.room);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, groups.size()).first;
      groups.push_back({m, ids, {}, semanticMeshName(ids) + "_m" + std::to_string(m)});
    }
    groups[it->second].triangles.push_back(uint32_t(t));
  }
  return groups;
}

/// PNG bytes of a texture (compression 6: small and deterministic).
std::string encodePng(const Texture& t) {
  if (t.width <= 0 || t.height <= 0 || t.rgb.size() < size_t(t.width) * size_t(t.height) * 3) {
    throw InvalidArgument("texture '" + t.name + "': size does not match its pixels");
  }
  const cv::Mat rgb(t.height, t.width, CV_8UC3, const_cast<uint8_t*>(t.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<uchar> buf;
  if (!cv::imencode(".png", bgr, buf, {cv::IMWRITE_PNG_COMPRESSION, 6})) {
    throw IoError("texture '" + t.name + "': PNG encoding failed");
  }
  return std::string(reinterpret_cast<const char*>(buf.data()), buf.size());
}

std::vector<std::string> encodeTextures(const Scene& s) {
  std::vector<std::string> png;
  png.reserve(s.textures.size());
  for (const auto& t : s.textures) png.push_back(t ? encodePng(*t) : std::string());
  return png;
}

/// A file / material name of letters, digits, '_', '-' and '.'.
std::string sanitize(const std::string& name, const std::string& fallback) {
  std::string out;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
    out += ok ? c : '_';
  }
  // No extension-like tail from file names ("wood.png" -> "wood").
  if (out.size() > 4) {
    std::string tail = out.substr(out.size() - 4);
    std::transform(tail.begin(), tail.end(), tail.begin(), [](char c) { return char(std::tolower(c)); });
    if (tail == ".png" || tail == ".jpg") out.resize(out.size() - 4);
  }
  while (!out.empty() && out.front() == '.') out.erase(out.begin());
  return out.empty() ? fallback : out;
}

/// Unique sanitized names: the k-th of `names`, with "_<k>" added where one repeats.
std::vector<std::string> uniqueNames(const std::vector<std::string>& names, const std::string& prefix) {
  std::vector<std::string> out;
  std::set<std::string> used;
  for (size_t k = 0; k < names.size(); ++k) {
    std::string n = sanitize(names[k], prefix + std::to_string(k));
    if (used.count(n)) n += "_" + std::to_string(k);
    while (used.count(n)) n += "_";
    used.insert(n);
    out.push_back(n);
  }
  return out;
}

std::vector<std::string> textureNames(const Scene& s) {
  std::vector<std::string> names;
  for (const auto& t : s.textures) names.push_back(t ? t.get()->name : std::string());
  return uniqueNames(names, "texture");
}

std::vector<std::string> materialNames(const Scene& s) {
  std::vector<std::string> names;
  for (const auto& m : s.materials) names.push_back(m.name);
  if (names.empty()) names.push_back("default");
  return uniqueNames(names, "material");
}

bool hasTexture(const Scene& s, const Material& m, const std::vector<std::string>& png) {
  return m.texture >= 0 && size_t(m.texture) < s.textures.size() && !png[size_t(m.texture)].empty();
}

// ---- GLB ----
// Written directly (glTF 2.0 binary: a JSON chunk and a BIN chunk). assimp 5.2's "glb2"
// exporter copies its whole buffer for every accessor it adds, which takes seconds per house.

/// JSON string literal.
std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", unsigned(static_cast<unsigned char>(c)));
      o += buf;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

/// A float that reads back bit-exactly.
std::string jsonFloat(float v) {
  if (!std::isfinite(v)) return "0";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", double(v));
  return buf;
}

class GlbBuilder {
 public:
  /// Appends bytes (4-byte aligned) as a bufferView; returns its index.
  int view(const void* data, size_t bytes, int target) {
    while (bin_.size() % 4) bin_.push_back('\0');
    const size_t offset = bin_.size();
    bin_.append(static_cast<const char*>(data), bytes);
    std::string v = "{\"buffer\":0,\"byteOffset\":" + std::to_string(offset) + ",\"byteLength\":" + std::to_string(bytes);
    if (target) v += ",\"target\":" + std::to_string(target);
    views_.push_back(v + "}");
    return int(views_.size()) - 1;
  }
  /// A float accessor of `comps` components over `count` elements; with min / max when asked.
  int floats(const std::vector<float>& data, int comps, bool bounds) {
    const size_t count = data.size() / size_t(comps);
    const int v = view(data.data(), data.size() * sizeof(float), 34962);
    static const char* kType[] = {"", "SCALAR", "VEC2", "VEC3", "VEC4"};
    std::string a = "{\"bufferView\":" + std::to_string(v) + ",\"componentType\":5126,\"count\":" + std::to_string(count) +
                    ",\"type\":\"" + kType[comps] + "\"";
    if (bounds && count > 0) {
      std::vector<float> lo(data.begin(), data.begin() + comps), hi = lo;
      for (size_t i = 0; i < count; ++i) {
        for (int c = 0; c < comps; ++c) {
          lo[size_t(c)] = std::min(lo[size_t(c)], data[i * size_t(comps) + size_t(c)]);
          hi[size_t(c)] = std::max(hi[size_t(c)], data[i * size_t(comps) + size_t(c)]);
        }
      }
      a += ",\"min\":[";
      for (int c = 0; c < comps; ++c) a += (c ? "," : "") + jsonFloat(lo[size_t(c)]);
      a += "],\"max\":[";
      for (int c = 0; c < comps; ++c) a += (c ? "," : "") + jsonFloat(hi[size_t(c)]);
      a += "]";
    }
    accessors_.push_back(a + "}");
    return int(accessors_.size()) - 1;
  }
  /// Triangle indices: uint16 when they fit, else uint32.
  int indices(const std::vector<uint32_t>& idx, size_t vertexCount) {
    int v = 0, type = 5125;
    if (vertexCount <= 65535) {
      std::vector<uint16_t> small(idx.begin(), idx.end());
      v = view(small.data(), small.size() * 2, 34963);
      type = 5123;
    } else {
      v = view(idx.data(), idx.size() * 4, 34963);
    }
    accessors_.push_back("{\"bufferView\":" + std::to_string(v) + ",\"componentType\":" + std::to_string(type) +
                         ",\"count\":" + std::to_string(idx.size()) + ",\"type\":\"SCALAR\"}");
    return int(accessors_.size()) - 1;
  }
  std::string& bin() { return bin_; }
  const std::vector<std::string>& views() const { return views_; }
  const std::vector<std::string>& accessors() const { return accessors_; }

 private:
  std::string bin_;
  std::vector<std::string> views_, accessors_;
};

std::string joinJson(const std::vector<std::string>& items) {
  std::string o = "[";
  for (size_t k = 0; k < items.size(); ++k) o += (k ? "," : "") + items[k];
  return o + "]";
}

void appendU32(std::string& out, uint32_t v) {
  for (int k = 0; k < 4; ++k) out += char((v >> (8 * k)) & 0xffu);
}

std::string glbBytes(const Scene& s, const std::vector<std::string>& png) {
  const std::vector<Group> groups = groupTriangles(s);
  if (groups.empty()) throw InvalidArgument("scene '" + s.name + "': no triangles to export");
  const std::vector<std::string> matNames = materialNames(s);
  const std::vector<std::string> texNames = textureNames(s);
  const bool hasUv = s.uvs.size() == s.positions.size() && !s.uvs.empty();
  const bool hasNormals = s.normals.size() == s.positions.size() && !s.normals.empty();
  const bool hasColors = s.colors.size() == s.positions.size() && !s.colors.empty();
  GlbBuilder b;

  // Meshes: one per group, vertices deduplicated within it (bit-equal attributes).
  std::vector<std::string> meshes, nodes;
  std::string children;
  std::vector<int> remap(s.positions.size(), -1);
  for (size_t g = 0; g < groups.size(); ++g) {
    const Group& gr = groups[g];
    std::vector<float> pos, nor, uv, col;
    std::vector<uint32_t> idx;
    std::unordered_map<std::string, uint32_t> seen;
    std::vector<uint32_t> touched;
    for (uint32_t t : gr.triangles) {
      for (int c = 0; c < 3; ++c) {
        const uint32_t v = s.indices[3 * size_t(t) + size_t(c)];
        if (remap[v] < 0) {
          float key[11] = {s.positions[v].x(), s.positions[v].y(), s.positions[v].z(), 0, 0, 0, 0, 0, 0, 0, 0};
          if (hasNormals) {
            key[3] = s.normals[v].x();
            key[4] = s.normals[v].y();
            key[5] = s.normals[v].z();
          }
          if (hasUv) {
            key[6] = s.uvs[v].x();
            key[7] = 1.0f - s.uvs[v].y();  // glTF: v = 0 at the image's top
          }
          if (hasColors) {
            key[8] = s.colors[v].x();
            key[9] = s.colors[v].y();
            key[10] = s.colors[v].z();
          }
          const std::string k(reinterpret_cast<const char*>(key), sizeof(key));
          auto [it, inserted] = seen.emplace(k, uint32_t(pos.size() / 3));
          if (inserted) {
            pos.insert(pos.end(), key, key + 3);
            if (hasNormals) nor.insert(nor.end(), key + 3, key + 6);
            if (hasUv) uv.insert(uv.end(), key + 6, key + 8);
            if (hasColors) col.insert(col.end(), key + 8, key + 11);
          }
          remap[v] = int(it->second);
          touched.push_back(v);
        }
        idx.push_back(uint32_t(remap[v]));
      }
    }
    for (uint32_t v : touched) remap[v] = -1;
    std::string attrs = "\"POSITION\":" + std::to_string(b.floats(pos, 3, true));
    if (hasNormals) attrs += ",\"NORMAL\":" + std::to_string(b.floats(nor, 3, false));
    if (hasUv) attrs += ",\"TEXCOORD_0\":" + std::to_string(b.floats(uv, 2, false));
    if (hasColors) attrs += ",\"COLOR_0\":" + std::to_string(b.floats(col, 3, false));
    const int ia = b.indices(idx, pos.size() / 3);
    const size_t mat = std::min(size_t(gr.material), std::max<size_t>(1, s.materials.size()) - 1);
    meshes.push_back("{\"name\":" + jsonString(gr.name) + ",\"primitives\":[{\"attributes\":{" + attrs +
                     "},\"indices\":" + std::to_string(ia) + ",\"material\":" + std::to_string(mat) + ",\"mode\":4}]}");
    nodes.push_back("{\"name\":" + jsonString(gr.name) + ",\"mesh\":" + std::to_string(g) + "}");
    children += (g ? "," : "") + std::to_string(g + 1);
  }
  // Images, textures, materials.
  std::vector<std::string> images, textures, materials;
  std::vector<int> textureIndex(s.textures.size(), -1);
  for (size_t k = 0; k < s.textures.size(); ++k) {
    if (png[k].empty()) continue;
    const int v = b.view(png[k].data(), png[k].size(), 0);
    textureIndex[k] = int(textures.size());
    images.push_back("{\"name\":" + jsonString(texNames[k] + ".png") + ",\"bufferView\":" + std::to_string(v) +
                     ",\"mimeType\":\"image/png\"}");
    textures.push_back("{\"name\":" + jsonString(texNames[k]) + ",\"sampler\":0,\"source\":" +
                       std::to_string(images.size() - 1) + "}");
  }
  const size_t nm = std::max<size_t>(1, s.materials.size());
  for (size_t k = 0; k < nm; ++k) {
    const Material m = k < s.materials.size() ? s.materials[k] : Material{"default", {0.8f, 0.8f, 0.8f}, -1};
    const bool textured = hasTexture(s, m, png);
    const Vec3f c = textured ? Vec3f{1, 1, 1} : m.diffuse;  // a texture is not tinted
    std::string pbr = "\"baseColorFactor\":[" + jsonFloat(c.x()) + "," + jsonFloat(c.y()) + "," + jsonFloat(c.z()) + ",1]";
    if (textured) pbr += ",\"baseColorTexture\":{\"index\":" + std::to_string(textureIndex[size_t(m.texture)]) + "}";
    pbr += ",\"metallicFactor\":0,\"roughnessFactor\":0.9";
    materials.push_back("{\"name\":" + jsonString(matNames[k]) + ",\"pbrMetallicRoughness\":{" + pbr +
                        "},\"extras\":{\"diffuse\":[" + jsonFloat(m.diffuse.x()) + "," + jsonFloat(m.diffuse.y()) + "," +
                        jsonFloat(m.diffuse.z()) + "]}}");
  }
  while (b.bin().size() % 4) b.bin().push_back('\0');

  const std::string root = s.name.empty() ? std::string("scene") : s.name;
  std::string json = "{\"asset\":{\"version\":\"2.0\",\"generator\":\"justask\"},\"scene\":0,\"scenes\":[{\"name\":" +
                     jsonString(root) + ",\"nodes\":[0]}],\"nodes\":[{\"name\":" + jsonString(root) +
                     ",\"children\":[" + children + "]}";
  for (const auto& n : nodes) json += "," + n;
  json += "],\"meshes\":" + joinJson(meshes) + ",\"materials\":" + joinJson(materials);
  if (!textures.empty()) {
    json += ",\"textures\":" + joinJson(textures) + ",\"images\":" + joinJson(images) +
            ",\"samplers\":[{\"magFilter\":9729,\"minFilter\":9987,\"wrapS\":10497,\"wrapT\":10497}]";
  }
  json += ",\"accessors\":" + joinJson(b.accessors()) + ",\"bufferViews\":" + joinJson(b.views()) +
          ",\"buffers\":[{\"byteLength\":" + std::to_string(b.bin().size()) + "}]}";
  while (json.size() % 4) json += ' ';

  std::string out;
  out.reserve(28 + json.size() + b.bin().size());
  out += "glTF";
  appendU32(out, 2);
  appendU32(out, uint32_t(12 + 8 + json.size() + 8 + b.bin().size()));
  appendU32(out, uint32_t(json.size()));
  out += "JSON";
  out += json;
  appendU32(out, uint32_t(b.bin().size()));
  out += std::string("BIN\0", 4);
  out += b.bin();
  return out;
}

// ---- OBJ ----

/// Appends q / 10^decimals in fixed notation ("-1.2500").
void appendFixed(std::string& out, int64_t q, int decimals) {
  static const int64_t kPow[] = {1, 10, 100, 1000, 10000, 100000, 1000000};
  if (q < 0) {
    out += '-';
    q = -q;
  }
  const int64_t p = kPow[decimals];
  out += std::to_string(q / p);
  out += '.';
  std::string frac = std::to_string(q % p);
  out.append(size_t(decimals) - frac.size(), '0');
  out += frac;
}

int64_t quantize(float v, double scale) {
  const double q = std::round(double(v) * scale);
  return q == 0 ? 0 : int64_t(q);  // no "-0"
}

struct KeyHash {
  size_t operator()(const std::array<int64_t, 6>& k) const {
    uint64_t h = 1469598103934665603ull;
    for (int64_t v : k) h = (h ^ uint64_t(v)) * 1099511628211ull;
    return size_t(h);
  }
};

/// Deduplicates quantized tuples, numbering them in first-use order (1-based).
class Dedup {
 public:
  uint32_t add(const std::array<int64_t, 6>& key, bool& isNew) {
    auto [it, inserted] = map_.emplace(key, uint32_t(map_.size() + 1));
    isNew = inserted;
    return it->second;
  }

 private:
  std::unordered_map<std::array<int64_t, 6>, uint32_t, KeyHash> map_;
};

struct ObjText {
  std::string obj, mtl;
};

ObjText objBytes(const Scene& s, const std::string& mtlName, const std::vector<std::string>& png) {
  const std::vector<Group> groups = groupTriangles(s);
  if (groups.empty()) throw InvalidArgument("scene '" + s.name + "': no triangles to export");
  const std::vector<std::string> matNames = materialNames(s);
  const std::vector<std::string> texNames = textureNames(s);
  const bool hasUv = s.uvs.size() == s.positions.size() && !s.uvs.empty();
  const bool hasNormals = s.normals.size() == s.positions.size() && !s.normals.empty();
  const bool hasColors = s.colors.size() == s.positions.size() && !s.colors.empty();

  // Vertex, UV and normal ids per scene vertex; the lists in first-use order (group order).
  const size_t nv = s.positions.size();
  std::vector<uint32_t> vId(nv, 0), tId(nv, 0), nId(nv, 0);
  std::string vText, tText, nText;
  Dedup vd, td, nd;
  for (const Group& g : groups) {
    for (uint32_t t : g.triangles) {
      for (int c = 0; c < 3; ++c) {
        const uint32_t v = s.indices[3 * size_t(t) + size_t(c)];
        if (vId[v]) continue;
        bool isNew = false;
        const Vec3f& p = s.positions[v];
        std::array<int64_t, 6> key{quantize(p.x(), 1e4), quantize(p.y(), 1e4), quantize(p.z(), 1e4), 0, 0, 0};
        if (hasColors) key = {key[0], key[1], key[2], quantize(s.colors[v].x(), 1e3), quantize(s.colors[v].y(), 1e3), quantize(s.colors[v].z(), 1e3)};
        vId[v] = vd.add(key, isNew);
        if (isNew) {
          vText += "v ";
          for (int k = 0; k < 3; ++k) {
            appendFixed(vText, key[size_t(k)], 4);
            vText += k < 2 || hasColors ? " " : "\n";
          }
          if (hasColors) {
            for (int k = 3; k < 6; ++k) {
              appendFixed(vText, key[size_t(k)], 3);
              vText += k < 5 ? " " : "\n";
            }
          }
        }
        if (hasUv) {
          const std::array<int64_t, 6> uk{quantize(s.uvs[v].x(), 1e5), quantize(s.uvs[v].y(), 1e5), 0, 0, 0, 0};
          tId[v] = td.add(uk, isNew);
          if (isNew) {
            tText += "vt ";
            appendFixed(tText, uk[0], 5);
            tText += ' ';
            appendFixed(tText, uk[1], 5);
            tText += '\n';
          }
        }
        if (hasNormals) {
          const Vec3f& n = s.normals[v];
          const std::array<int64_t, 6> nk{quantize(n.x(), 1e4), quantize(n.y(), 1e4), quantize(n.z(), 1e4), 0, 0, 0};
          nId[v] = nd.add(nk, isNew);
          if (isNew) {
            nText += "vn ";
            for (int k = 0; k < 3; ++k) {
              appendFixed(nText, nk[size_t(k)], 4);
              nText += k < 2 ? ' ' : '\n';
            }
          }
        }
      }
    }
  }
  ObjText out;
  std::string& o = out.obj;
  o.reserve(vText.size() + tText.size() + nText.size() + s.indices.size() * 12);
  o += "# justask scene " + s.name + ": z-up, metres\n";
  o += "mtllib " + mtlName + "\n";
  o += vText;
  o += tText;
  o += nText;
  for (const Group& g : groups) {
    o += "g " + g.name + "\n";
    o += "usemtl " + matNames[std::min(size_t(g.material), matNames.size() - 1)] + "\n";
    for (uint32_t t : g.triangles) {
      o += 'f';
      for (int c = 0; c < 3; ++c) {
        const uint32_t v = s.indices[3 * size_t(t) + size_t(c)];
        o += ' ';
        o += std::to_string(vId[v]);
        if (hasUv || hasNormals) {
          o += '/';
          if (hasUv) o += std::to_string(tId[v]);
          if (hasNormals) {
            o += '/';
            o += std::to_string(nId[v]);
          }
        }
      }
      o += '\n';
    }
  }
  // Materials.
  std::string& m = out.mtl;
  m += "# justask scene " + s.name + "\n";
  const size_t nm = std::max<size_t>(1, s.materials.size());
  for (size_t k = 0; k < nm; ++k) {
    const Material mat = k < s.materials.size() ? s.materials[k] : Material{"default", {0.8f, 0.8f, 0.8f}, -1};
    m += "\nnewmtl " + matNames[k] + "\n";
    auto color = [&](const char* key, float r, float g, float b) {
      m += key;
      for (float c : {r, g, b}) {
        m += ' ';
        appendFixed(m, quantize(std::clamp(c, 0.0f, 1.0f), 1e4), 4);
      }
      m += '\n';
    };
    color("Ka", 0, 0, 0);
    color("Kd", mat.diffuse.x(), mat.diffuse.y(), mat.diffuse.z());
    color("Ks", 0, 0, 0);
    m += "d 1.0\nillum 1\n";
    if (hasTexture(s, mat, png)) m += "map_Kd textures/" + texNames[size_t(mat.texture)] + ".png\n";
  }
  return out;
}

std::string stripObjExtension(const std::string& path) {
  if (path.size() > 4) {
    std::string tail = path.substr(path.size() - 4);
    std::transform(tail.begin(), tail.end(), tail.begin(), [](char c) { return char(std::tolower(c)); });
    if (tail == ".obj") return path.substr(0, path.size() - 4);
  }
  return path;
}

void writeObjWith(const Scene& scene, const std::string& objPath, const std::vector<std::string>& png) {
  namespace fs = std::filesystem;
  const std::string base = stripObjExtension(objPath);
  const std::string mtlPath = base + ".mtl";
  const std::string mtlName = fs::path(mtlPath).filename().string();
  const ObjText text = objBytes(scene, mtlName, png);
  const fs::path dir = fs::path(objPath).parent_path();
  const std::vector<std::string> texNames = textureNames(scene);
  for (size_t k = 0; k < png.size(); ++k) {
    if (png[k].empty()) continue;
    writeFileAtomic((dir / "textures" / (texNames[k] + ".png")).string(), png[k]);
  }
  writeFileAtomic(mtlPath, text.mtl);
  writeFileAtomic(objPath, text.obj);
}

}  // namespace

void writeGlb(const Scene& scene, const std::string& path) {
  writeFileAtomic(path, glbBytes(scene, encodeTextures(scene)));
}

void writeObj(const Scene& scene, const std::string& objPath) { writeObjWith(scene, objPath, encodeTextures(scene)); }

void writeScanFolder(const Scene& scene, const std::string& dir) {
  const std::string& scan = scene.name;
  if (scan.empty() || scan.find('/') != std::string::npos || scan.find('\\') != std::string::npos || scan == "." ||
      scan == "..") {
    throw InvalidArgument("writeScanFolder: scene name '" + scan + "' is not a usable scan id");
  }
  const std::string folder = joinPath(dir, scan);
  const std::vector<std::string> png = encodeTextures(scene);
  writeFileAtomic(joinPath(folder, scan + ".glb"), glbBytes(scene, png));
  writeObjWith(scene, joinPath(folder, scan + ".obj"), png);
  writeFileAtomic(joinPath(folder, scan + "_semantic.json"), semanticJson(scene));
}

}  // namespace justask::scene
